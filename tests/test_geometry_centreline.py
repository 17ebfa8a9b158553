"""Tests of the centreline kernels (railexu.geometry.centreline) against the outside world.

The kernels are the one implementation of the centreline's position, frame and projection
(``Alignment.position``/``frame``/``project`` and the co-simulation's hot paths call them).
References:

* a circle and a helix (constant curvature, grade and cant): closed forms of the position,
  of the canted frame ``Rz(psi) Ry(-theta) Rx(phi_c)`` and of the closest point of points
  offset in the normal plane;
* a clothoid transition with a cant ramp and a grade: the tangent against a central difference
  of the position (the table is integrated, the frame is closed form), the cant roll and the
  grade read off the frame, and the projection against a brute-force minimum-distance search
  written here.
"""
from __future__ import annotations

import numpy as np
import pytest
from scipy.optimize import minimize_scalar

from railexu.geometry import Alignment
from railexu.geometry.centreline import (CentrelineData, centreline_eval, centreline_project,
                                         centreline_seed)

R, H, D = 500.0, 0.15, 1.5   # radius [m], cant [m], cant base [m]


def _rz(a):
    c, s = np.cos(a), np.sin(a)
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])


def _ry(a):
    c, s = np.cos(a), np.sin(a)
    return np.array([[c, 0.0, s], [0.0, 1.0, 0.0], [-s, 0.0, c]])


def _rx(a):
    c, s = np.cos(a), np.sin(a)
    return np.array([[1.0, 0.0, 0.0], [0.0, c, -s], [0.0, s, c]])


def _eval(data, s):
    pos = np.empty((s.size, 3))
    fr = np.empty((s.size, 3, 3))
    for i, si in enumerate(s):
        centreline_eval(*data, si, pos[i], fr[i])
    return pos, fr


@pytest.mark.parametrize("sign", [1.0, -1.0])
@pytest.mark.parametrize("grade", [0.0, 0.02])
def test_circle_and_helix_closed_form(sign, grade):
    """Constant curvature kappa = sign/R, grade g, cant h from heading 0 at the origin: a helix
    with plan radius ``cos(theta)/|kappa|``, ``r = (Rp sin(kappa s), sign Rp (1 - cos(kappa s)),
    g s)`` (``Rp = cos(theta)/|kappa|``, ``cos theta = sqrt(1 - g^2)``), frame
    ``Rz(kappa s) Ry(-theta) Rx(-asin(h/d))``. Position < 1e-9 m, frame < 1e-9."""
    k = sign / R
    L = 400.0
    al = Alignment(stations=[0.0, L], curvature=[k, k], cant=[H, H], grade=[grade, grade],
                   cant_base=D)
    data = al.kernel_data
    assert isinstance(data, CentrelineData)
    s = np.linspace(0.0, L, 2001)
    pos, fr = _eval(data, s)
    cth = np.sqrt(1.0 - grade ** 2)
    rp = cth * R
    exact = np.stack([rp * np.sin(s / R), sign * rp * (1.0 - np.cos(s / R)), grade * s], axis=1)
    assert np.abs(pos - exact).max() < 1e-9
    theta, phi = np.arcsin(grade), -np.arcsin(H / D)
    A = np.stack([_rz(k * si) @ _ry(-theta) @ _rx(phi) for si in s])
    assert np.abs(fr - A).max() < 1e-9
    # the Alignment methods are these kernels
    np.testing.assert_array_equal(al.position(s), pos)
    np.testing.assert_array_equal(al.frame(s), fr)


@pytest.mark.parametrize("grade", [0.0, 0.02])
def test_circle_projection_exact(grade):
    """Points ``r(s) + y l(s) + z n(s)`` (closed-form r, l, n of the helix above, |y| <= 1.5 m,
    |z| <= 0.5 m) lie in the normal plane at ``s``, so their projection is ``s`` exactly:
    from guesses 5 cm off with 2 Newton iterations (the hot path) and from the nearest table
    point with 4 (|error| < 1e-9 m)."""
    k = 1.0 / R
    L = 400.0
    al = Alignment(stations=[0.0, L], curvature=[k, k], cant=[H, H], grade=[grade, grade],
                   cant_base=D)
    data = al.kernel_data
    rng = np.random.default_rng(3)
    s = np.linspace(5.0, L - 5.0, 200)
    y = rng.uniform(-1.5, 1.5, s.size)
    z = rng.uniform(-0.5, 0.5, s.size)
    theta, phi = np.arcsin(grade), -np.arcsin(H / D)
    rp = np.sqrt(1.0 - grade ** 2) * R
    p = np.empty((s.size, 3))
    for i, si in enumerate(s):
        A = _rz(k * si) @ _ry(-theta) @ _rx(phi)
        r = np.array([rp * np.sin(k * si), rp * (1.0 - np.cos(k * si)), grade * si])
        p[i] = r + y[i] * A[:, 1] + z[i] * A[:, 2]
    guess = s + 0.05 * np.where(np.arange(s.size) % 2, 1.0, -1.0)
    out = guess.copy()
    centreline_project(*data, p, out, 2)
    assert np.abs(out - s).max() < 1e-9
    out = np.empty(s.size)
    centreline_seed(*data, p, out)
    assert np.abs(out - s).max() <= al.table_step / 2 + 1e-12
    centreline_project(*data, p, out, 4)
    assert np.abs(out - s).max() < 1e-9


def _transition():
    """Straight, clothoid with a cant ramp and a grade change, circle (left)."""
    return Alignment(stations=[0.0, 30.0, 110.0, 200.0], curvature=[0.0, 0.0, 1 / 300, 1 / 300],
                     cant=[0.0, 0.0, 0.12, 0.12], grade=[0.0, 0.0, 0.015, 0.015])


def test_transition_frame_against_position_and_diagrams():
    """Clothoid transition: the tangent column equals the central difference of the position
    (integrated table vs closed-form heading, away from the stations where the grade and
    curvature have kinks; < 1e-7, the derivative error of the cubic Hermite table, about
    ``h^3 max|r''''| / 96 ~ 3e-8`` with ``|r''''| ~ 3 kappa kappa'`` and h = 2 m);
    ``t . e_z = g(s)`` and ``l . e_z = sin(phi_c) cos(theta) = -(h/d) sqrt(1 - g^2)`` with the
    design diagrams ``g, h`` linear in ``s``; the frames orthonormal and right-handed."""
    al = _transition()
    data = al.kernel_data
    s = np.linspace(1.0, 199.0, 397)
    pos, fr = _eval(data, s)
    e = 1e-3
    pp, _ = _eval(data, s + e)
    pm, _ = _eval(data, s - e)
    smooth = np.abs(s[:, None] - al.stations[None, :]).min(axis=1) > 2 * e
    assert np.abs((pp - pm) / (2 * e) - fr[:, :, 0])[smooth].max() < 1e-7
    g = np.interp(s, al.stations, al.grade)
    h = np.interp(s, al.stations, al.cant)
    np.testing.assert_allclose(fr[:, 2, 0], g, atol=1e-15)
    np.testing.assert_allclose(fr[:, 2, 1], -(h / al.cant_base) * np.sqrt(1 - g * g), atol=1e-15)
    eye = np.einsum("nji,njk->nik", fr, fr)
    np.testing.assert_allclose(eye, np.broadcast_to(np.eye(3), eye.shape), atol=1e-14)
    np.testing.assert_allclose(np.linalg.det(fr), 1.0, atol=1e-14)


def test_transition_projection_against_brute_force():
    """Points up to 2 m beside and 0.6 m above the transition: the Newton projection from the
    nearest table point equals the arc length minimising ``|p - r(s)|`` found by a bounded
    scalar search on the kernel position (the search is accurate to about 1e-7 m)."""
    al = _transition()
    data = al.kernel_data
    rng = np.random.default_rng(7)
    n = 40
    s_true = rng.uniform(5.0, 195.0, n)
    _, fr = _eval(data, s_true)
    base, _ = _eval(data, s_true)
    # offsets with a longitudinal part too, so the closest point is not s_true
    p = (base + rng.uniform(-2, 2, n)[:, None] * fr[:, :, 1]
         + rng.uniform(-0.6, 0.6, n)[:, None] * fr[:, :, 2]
         + rng.uniform(-0.3, 0.3, n)[:, None] * fr[:, :, 0])
    out = np.empty(n)
    centreline_seed(*data, p, out)
    centreline_project(*data, p, out, 6)
    pc = np.empty(3)
    fc = np.empty((3, 3))

    def dist2(x, q):
        centreline_eval(*data, x, pc, fc)
        return float(((q - pc) ** 2).sum())

    for q, s_k, s0 in zip(p, out, s_true):
        res = minimize_scalar(dist2, bounds=(s0 - 1.0, s0 + 1.0), args=(q,), method="bounded",
                              options={"xatol": 1e-10})
        assert abs(s_k - res.x) < 1e-6
        # and Newton's root is a minimum at least as deep as the search's
        assert dist2(s_k, q) <= res.fun + 1e-12


def test_kernels_clamp_to_the_stations():
    """Outside ``[s_min, s_max]`` the kernels evaluate at the end (the projection is clipped)."""
    al = _transition()
    data = al.kernel_data
    pos_end, fr_end = _eval(data, np.array([al.s_max]))
    pos_out, fr_out = _eval(data, np.array([al.s_max + 3.0]))
    np.testing.assert_array_equal(pos_out, pos_end)
    np.testing.assert_array_equal(fr_out, fr_end)
    p = pos_end + 5.0 * fr_end[:, :, 0]
    out = np.array([al.s_max - 1.0])
    centreline_project(*data, p, out, 4)
    assert out[0] == al.s_max


def test_speed_drive_on_a_circle():
    """The speed drive's centreline kernel (``drive_tangent_core``) and force on the helix
    above, against the closed forms: a car body at ``r(s) + y l(s) + z n(s)`` projects to
    ``s`` (from a guess 5 cm off), the tangent is ``Rz(psi) Ry(-theta) e_x``; the PD force
    along it is ``k (s0 + v t - s) + c (v - v . t)`` with ``k = M (2 pi f)^2``,
    ``c = 2 M (2 pi f)`` (module docstring of railexu.cosim.drive)."""
    from railexu.cosim.drive import SpeedDrive, drive_tangent_core
    k_c, grade, L = 1.0 / R, 0.02, 400.0
    al = Alignment(stations=[0.0, L], curvature=[k_c, k_c], cant=[H, H], grade=[grade, grade],
                   cant_base=D)
    theta, phi = np.arcsin(grade), -np.arcsin(H / D)
    rp = np.sqrt(1.0 - grade ** 2) * R
    s, y, z = 123.4, 0.3, 1.2
    A = _rz(k_c * s) @ _ry(-theta) @ _rx(phi)
    p = np.array([rp * np.sin(k_c * s), rp * (1.0 - np.cos(k_c * s)), grade * s])
    p = p + y * A[:, 1] + z * A[:, 2]
    s_est = np.array([s + 0.05])
    tg = np.empty(3)
    drive_tangent_core(p.reshape(1, 3), s_est, tg, *al.kernel_data)
    assert s_est[0] == pytest.approx(s, abs=1e-9)
    np.testing.assert_allclose(tg, A[:, 0], atol=1e-12)
    M, speed, f_d, t = 4.0e4, 30.0, 0.3, 0.5
    drive = SpeedDrive(al.kernel_data, M, speed, s0=s - speed * t + 0.01, frequency=f_d)
    drive.s_cb[0] = s + 0.05
    v = 29.0 * A[:, 0] + 0.2 * A[:, 1]
    F = drive.force(p, v, t)
    w = 2 * np.pi * f_d
    f = M * w * w * 0.01 + 2 * M * w * (speed - 29.0)   # s_ref - s = 0.01 m, v . t = 29 m/s
    assert drive.force_value == pytest.approx(f, rel=1e-9)
    np.testing.assert_allclose(F, f * A[:, 0], rtol=1e-9, atol=1e-9)
    # the same body as coordinates of a vehicle: p = p_ref + q[j:j+3], v = qt[j:j+3]
    drive.s_cb[0] = s + 0.05
    p_ref = np.array([1.0, -2.0, 0.5])
    q = np.zeros(12)
    qt = np.zeros(12)
    q[7:10] = p - p_ref
    qt[7:10] = v
    F2 = drive.force_at(q, qt, 7, p_ref, t)
    assert drive.force_value == pytest.approx(f, rel=1e-9)
    np.testing.assert_allclose(F2, f * A[:, 0], rtol=1e-9, atol=1e-9)
