"""Wheel-rail contact detection (reference paper, Section 4.2, eqs. 8-9).

detect_core interface (binding for railexu.contact.forces)
==========================================================
::

    detect_core(fk, fc, tk, tc, rk, rc, rscan, side_sign, e0, r0,
                wheel_pos, wheel_rot, rail_pos, rail_frame, n_scan, out) -> int

All float64, C-contiguous. Numba ``njit(cache=True)``; no allocation except
small temporaries; call it from your own njit loop.

* ``fk (mf+1,)``, ``fc (mf, 8)``: wheel **flange** spline knots and coefficients
  (layout of :mod:`railexu.contact.spline`), parameter ``u`` in ``[fk[0], fk[-1]]``.
* ``tk (mt+1,)``, ``tc (mt, 8)``: wheel **tread** spline; ``tk[0] == fk[-1]``
  (one wheel parameter ``u`` runs from the back of the flange to the field side).
* ``rk (mr+1,)``, ``rc (mr, 8)``: rail spline; ``rscan (M, 3)`` rows
  ``(u_r, y_p, z_p)`` of coarse rail samples used to bracket intersections.
* ``side_sign``: +1 left wheel/rail, -1 right.
* ``e0`` [m]: lateral position of the tape-circle plane in the wheelset body
  frame (``y = side_sign * e0``); ``r0`` [m]: nominal rolling radius.
* ``wheel_pos (3,)``: wheelset centre (body origin), global [m];
  ``wheel_rot (3,3)``: body rotation, columns = body axes (x forward, y along the
  axle to the left, z up) in global. The spin angle about the axle may be anything.
* ``rail_pos (3,)``: global position of the rail **profile origin, the crown
  point** (not the cross-section centre: ``crown = centre + crown_height*zeta``);
  ``rail_frame (3,3)``: columns ``xi, eta, zeta`` (global); profile coordinates
  map as ``eta_local = side_sign * y_p``, ``zeta_local = z_p``. The rail is
  treated as locally prismatic along ``xi``.
* ``n_scan``: number of coarse samples of the wheel parameter (e.g. 64).
* ``out (n_points, NF)``: one row per contact point, at most ``n_points``
  (the caller's choice, 3 by default in :class:`WheelRailPair`). The rows
  with ``out[k, F_ACTIVE] == 1`` come first, ordered by decreasing
  interference; the rest are zero. Returns the number of rows with
  ``F_ACTIVE == 1`` **and** ``F_DELTA > 0``.

Fields of ``out[k]`` (constants ``F_*`` below; ``NF = 31``):

======  ===========  ==========================================================
0       F_ACTIVE     1.0 if a stationary point (eqs. 8) was found in the region
1       F_DELTA      interference [m] along the normal, > 0 penetration (eq. 9:
                     ``delta = -d . n_r``, ``d = p_w - p_r``); < 0 is a gap
2:5     F_PW         wheel point (global) [m]
5:8     F_PR         rail point (global) [m]
8:11    F_N          unit normal, rail outward (towards the wheel), global
11      F_KW_ROLL    wheel curvature in the rolling direction [1/m], convex +
                     (``cos(gamma_w)/rho``: 1 / rolling radius along the normal)
12      F_KW_LAT     wheel lateral (profile) curvature [1/m], convex +
13      F_KR_LAT     rail lateral (profile) curvature [1/m], convex +
14      F_KR_LONG    rail longitudinal curvature [1/m] (0: locally prismatic)
15      F_UW         wheel profile parameter u_w [m]
16,17   F_YW, F_ZW   wheel profile coordinates (y_p, z_p) of the contact [m]
18      F_UR         rail profile parameter u_r [m]
19,20   F_YR, F_ZR   rail profile coordinates (y_p, z_p) of the contact [m]
21      F_ANGLE      contact angle [rad] in the rail profile frame, positive when
                     the rail normal leans towards the track centre (flange side)
22      F_RHO        wheel radius at the contact point (distance to the axle) [m]
23      F_THETA      angle of the contact point about the axle from the lowest
                     point, positive forwards (along xi) [rad]
24:27   F_TX         unit longitudinal tangent (= xi, rolling direction), global
27:30   F_TY         unit lateral tangent ``n x t_x`` (to the left), global
30      F_REGION     0.0 on the tread spline, 1.0 on the flange spline (the split
                     of :func:`railexu.contact.spline.split_wheel`)
======  ===========  ==========================================================

Method
------
For a wheel profile parameter ``u`` the angle ``theta`` about the axle is the
one where the wheel surface normal is perpendicular to the rail tangent ``xi``
(closed form); the wheel point and its normal are projected into the rail
cross-section and the line ``p + t n_w`` is intersected with the rail profile
(Newton, bracketed by a coarse scan). ``g(u) = t`` is the gap along the
normal. A stationary point of ``g`` satisfies the paper's eqs. 8 exactly
(``n_r . t_w = 0`` for both wheel tangents, ``d . t_r = 0`` for both rail
tangents), because along the projected curve the wheel normal stays normal
and ``g'(u) = 0`` forces the rail tangent to be parallel to the wheel tangent.
``g`` is scanned at ``n_scan`` wheel samples over the whole wheel profile
(flange back to field side); **every** discrete local minimum of the samples
is refined by Brent's method on its two sample intervals (tolerance 1e-8 m in
``u``). Scan intervals next to contact (a sampled gap below ``SHOULDER_GAP``
and not both ends deeper than ``NECK_GAP``) are first subdivided
``SUBDIVIDE`` times, so that a shallow contact beside a deeper one (a
flange-root shoulder next to a tread contact) is not missed between two
samples. Two minima with interference between them belong to one contact
region (the gap at the neck between them, found by a golden-section search,
stays negative) and are merged, the deeper kept; separate regions
(a tread contact and a flange-root contact, say) each give a contact point,
with its own normal, curvatures and interference. The deepest ``n_points``
are reported; eq. 9 gives each interference. A scan of 64 samples finds every
interference deeper than 1 um on the grid of poses of the detection tests
(S1002 on 60E1; lateral shift -12..12 mm, yaw 0..30 mrad, roll +-5 mrad, both
gauges, inclinations 0, 1/40, 1/20), against a dense scan.

Within the Newton iterations of one time step, :func:`detect_local_core`
refines the points of that step's scan locally (Brent on a bracket about each
point, no scan), which is several times cheaper; two refined points are merged
into one region only where the gap is negative at samples (``JOIN_SAMPLE``
apart) all the way between them and at the neck, the scan's rule. The adaptive
rescan of :mod:`railexu.contact.forces` refines the points of the last scan
over several steps while the scan's margin (:func:`detect_scan_core`) allows.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field

import numba
import numpy as np

from .._validate import ParameterError, check_range
from ..conventions import side_sign as _side_sign
from .geometry import WheelsetGeometry
from .profiles import Profile
from .spline import FLANGE_SLOPE, ProfileSpline, spline_eval, split_wheel

__all__ = ["detect_core", "detect_scan_core", "detect_local_core", "detect", "WheelRailPair", "ContactPoint", "NF",
           "F_REGION", "MAX_POINTS",
           "F_ACTIVE", "F_DELTA", "F_PW", "F_PR", "F_N", "F_KW_ROLL", "F_KW_LAT", "F_KR_LAT",
           "F_KR_LONG", "F_UW", "F_YW", "F_ZW", "F_UR", "F_YR", "F_ZR", "F_ANGLE", "F_RHO",
           "F_THETA", "F_TX", "F_TY", "REGIONS"]

NF = 31
#: default largest number of contact points per wheel
MAX_POINTS = 3
F_REGION = 30
F_ACTIVE, F_DELTA, F_PW, F_PR, F_N = 0, 1, 2, 5, 8
F_KW_ROLL, F_KW_LAT, F_KR_LAT, F_KR_LONG = 11, 12, 13, 14
F_UW, F_YW, F_ZW, F_UR, F_YR, F_ZR = 15, 16, 17, 18, 19, 20
F_ANGLE, F_RHO, F_THETA, F_TX, F_TY = 21, 22, 23, 24, 27
REGIONS = ("tread", "flange")
#: subdivision of the scan intervals next to contact (second scan level)
SUBDIVIDE = 8
#: sampled gap [m] below which a scan interval counts as next to contact
SHOULDER_GAP = 1.5e-4
#: interference [m] of the shallower end above which an interval inside a contact region is
#: subdivided too (a region's edge may hide a shallow separate contact behind a small neck)
NECK_GAP = 3e-5
#: sampled gap [m] below which a local minimum of the samples is refined
REFINE_GAP = 5e-4
#: largest distance [m] along the wheel profile between the samples by which the local
#: refinement checks that two points share one interference region
JOIN_SAMPLE = 3e-4

_BIG = 1.0e9


@numba.njit(cache=True, inline="always")
def _wheel_point(fk, fc, tk, tc, u, sgn, e0, r0, wpos, ey, e1, e2, xi, eta, zeta, rpos, res):
    """Wheel sample at parameter u. res <- [cy, cz, Ny, Nz, P(3), N(3), rho, theta, b_n, kappa_lat,
    y, z]. Returns False if no theta exists (normal cannot be perpendicular to xi)."""
    # one inlined evaluation (the spline of the flange or of the tread): each inlined copy
    # costs compilation time
    if u < tk[0]:
        kk = fk
        cc = fc
    else:
        kk = tk
        cc = tc
    y, z, dy, dz, ddy, ddz = spline_eval(kk, cc, u)
    L = math.sqrt(dy * dy + dz * dz)
    ty = dy / L
    tz = dz / L
    ny = tz          # outward wheel normal in profile coordinates
    nz = -ty
    a_n = sgn * ny   # component along the axle ey
    b_n = -nz        # component along the radial direction (away from the axle)
    A = b_n * (e1[0] * xi[0] + e1[1] * xi[1] + e1[2] * xi[2])
    B = b_n * (e2[0] * xi[0] + e2[1] * xi[1] + e2[2] * xi[2])
    C = -a_n * (ey[0] * xi[0] + ey[1] * xi[1] + ey[2] * xi[2])
    R0 = math.sqrt(A * A + B * B)
    if R0 < 1e-14:
        if abs(C) > 1e-14:
            return False
        ct = 1.0
        st = 0.0
    else:
        ratio = C / R0
        if ratio > 1.0 or ratio < -1.0:
            return False
        cp = A / R0
        sp = B / R0
        sa = math.sqrt(1.0 - ratio * ratio)
        # the two solutions of A cos + B sin = C; keep the one nearest the lowest point
        c1 = cp * ratio - sp * sa
        s1 = sp * ratio + cp * sa
        c2 = cp * ratio + sp * sa
        s2 = sp * ratio - cp * sa
        if c1 >= c2:
            ct = c1
            st = s1
        else:
            ct = c2
            st = s2
    rho = r0 - z
    a = sgn * (e0 + y)
    for k in range(3):
        rad = ct * e1[k] + st * e2[k]
        res[4 + k] = wpos[k] + a * ey[k] + rho * rad
        res[7 + k] = a_n * ey[k] + b_n * rad
    dx = res[4] - rpos[0]
    dyy = res[5] - rpos[1]
    dzz = res[6] - rpos[2]
    res[0] = sgn * (dx * eta[0] + dyy * eta[1] + dzz * eta[2])
    res[1] = dx * zeta[0] + dyy * zeta[1] + dzz * zeta[2]
    res[2] = sgn * (res[7] * eta[0] + res[8] * eta[1] + res[9] * eta[2])
    res[3] = res[7] * zeta[0] + res[8] * zeta[1] + res[9] * zeta[2]
    res[10] = rho
    res[11] = st
    res[12] = b_n
    res[13] = (dy * ddz - dz * ddy) / (L * L * L)
    res[14] = y
    res[15] = z
    return True


@numba.njit(cache=True, inline="always")
def _intersect(rk, rc, rscan, rbox, cy, cz, Ny, Nz, v0, use_guess):
    """Intersect the line (cy, cz) + t (Ny, Nz) with the rail profile.
    Returns (ok, v, t)."""
    umin = rk[0]
    umax = rk[rk.shape[0] - 1]
    # quick reject: the line misses the bounding box of the rail samples (slab test)
    tlo = -1e300
    thi = 1e300
    if abs(Ny) < 1e-15:
        if cy < rbox[0] or cy > rbox[1]:
            return False, 0.0, _BIG
    else:
        ta = (rbox[0] - cy) / Ny
        tb = (rbox[1] - cy) / Ny
        tlo = min(ta, tb)
        thi = max(ta, tb)
    if abs(Nz) < 1e-15:
        if cz < rbox[2] or cz > rbox[3]:
            return False, 0.0, _BIG
    else:
        ta = (rbox[2] - cz) / Nz
        tb = (rbox[3] - cz) / Nz
        tlo = max(tlo, min(ta, tb))
        thi = min(thi, max(ta, tb))
    if tlo > thi or tlo > 0.03 or thi < -0.03:
        return False, 0.0, _BIG
    # one loop, one inlined spline evaluation (each inlined copy costs compilation time), in
    # phases: 0 Newton from the guess v0 (at most 12 steps, kept if it converges onto the
    # rail's outer side within 2 cm), 1 the bracket of the crossing nearest the wheel point
    # from the coarse rail samples, 2 safeguarded Newton inside the bracket (at most 60 steps),
    # 3 the evaluation at the converged point
    phase = 0 if use_guess else 1
    v = v0
    it = 0
    a = 0.0
    b = 0.0
    fa = 0.0
    while True:
        if phase == 1:
            M = rscan.shape[0]
            best = 1e300
            ia = -1
            fprev = (rscan[0, 1] - cy) * Nz - (rscan[0, 2] - cz) * Ny
            for i in range(1, M):
                f = (rscan[i, 1] - cy) * Nz - (rscan[i, 2] - cz) * Ny
                if (f <= 0.0 and fprev > 0.0) or (f >= 0.0 and fprev < 0.0):
                    w = fprev / (fprev - f)
                    yy = rscan[i - 1, 1] + w * (rscan[i, 1] - rscan[i - 1, 1])
                    zz = rscan[i - 1, 2] + w * (rscan[i, 2] - rscan[i - 1, 2])
                    t = (yy - cy) * Ny + (zz - cz) * Nz
                    opp = (-(rscan[i, 2] - rscan[i - 1, 2]) * Ny
                           + (rscan[i, 1] - rscan[i - 1, 1]) * Nz)
                    if abs(t) < best and opp < 0.0:
                        best = abs(t)
                        ia = i
                fprev = f
            if ia < 0:
                return False, 0.0, _BIG
            a = rscan[ia - 1, 0]
            b = rscan[ia, 0]
            # the sign of f at the bracket's start (the samples are the spline's points)
            fa = (rscan[ia - 1, 1] - cy) * Nz - (rscan[ia - 1, 2] - cz) * Ny
            v = 0.5 * (a + b)
            phase = 2
            it = 0
        ry, rz, dry, drz, _, _ = spline_eval(rk, rc, v)
        if phase == 3:
            break
        f = (ry - cy) * Nz - (rz - cz) * Ny
        fp = dry * Nz - drz * Ny
        if phase == 0:
            if fp == 0.0:
                phase = 1
                continue
            dv = -f / fp
            if dv > 0.004:
                dv = 0.004
            elif dv < -0.004:
                dv = -0.004
            v += dv
            if v < umin or v > umax:
                phase = 1
                continue
            if abs(dv) < 1e-11:
                t = (ry - cy) * Ny + (rz - cz) * Nz
                if abs(t) < 0.02 and (-drz * Ny + dry * Nz) < 0.0:
                    return True, v, t
                phase = 1
                continue
            it += 1
            if it == 12:
                phase = 1
        else:
            if (f > 0.0) == (fa > 0.0):
                a = v
                fa = f
            else:
                b = v
            vn = v - f / fp if fp != 0.0 else 0.5 * (a + b)
            if not (vn > min(a, b) and vn < max(a, b)):
                vn = 0.5 * (a + b)
            done = abs(vn - v) < 1e-12
            v = vn
            it += 1
            if done or it == 60:
                phase = 3
    t = (ry - cy) * Ny + (rz - cz) * Nz
    if abs(t) > 0.03:
        return False, 0.0, _BIG
    return True, v, t


@numba.njit(cache=True, inline="always")
def _gap(fk, fc, tk, tc, rk, rc, rscan, rbox, u, sgn, e0, r0, wpos, ey, e1, e2, xi, eta, zeta, rpos,
         res, v0, use_guess):
    """Gap g(u) along the wheel normal; returns (g, v, ok)."""
    if not _wheel_point(fk, fc, tk, tc, u, sgn, e0, r0, wpos, ey, e1, e2, xi, eta, zeta, rpos, res):
        return _BIG, v0, False
    ok, v, t = _intersect(rk, rc, rscan, rbox, res[0], res[1], res[2], res[3], v0, use_guess)
    if not ok:
        return _BIG, v0, False
    return t, v, True


@numba.njit(cache=True)
def _gap_call(fk, fc, tk, tc, rk, rc, rscan, rbox, u, sgn, e0, r0, wpos, ey, e1, e2, xi, eta, zeta,
              rpos, res, v0, use_guess):
    """:func:`_gap` as a called function, not inlined: for the neck search, the output rows and
    the first gap of the local search. Numba's inlining compiles every inlined copy anew, so
    the inlined copies are kept few: _gap is inlined twice (the scan's one loop over both
    levels, Brent's loop), and inside it the spline evaluation three times (once for the wheel
    and twice for the rail: Newton from the guess and inside the bracket share one loop). On
    this 2-core machine a first run compiled the 17 kernels in 46 s with _gap inlined four
    times and six spline evaluations in it, 30 s so; the cost of an evaluation is unchanged
    within the noise (benchmarks/bench_contact.py) and the results bit-identical. Calling
    this wrapper from Brent too saves 3 s more but costs 2 % on the local refinement."""
    return _gap(fk, fc, tk, tc, rk, rc, rscan, rbox, u, sgn, e0, r0, wpos, ey, e1, e2, xi, eta,
                zeta, rpos, res, v0, use_guess)


@numba.njit(cache=True, inline="always")
def _frames(wheel_rot, rail_frame, rscan):
    """Axle direction ey, the radial basis (e1 towards the rail, e2 = e1 x ey), rail axes
    (xi, eta, zeta) and the bounding box rbox of the rail samples."""
    ey = np.empty(3)
    e1 = np.empty(3)
    e2 = np.empty(3)
    xi = np.empty(3)
    eta = np.empty(3)
    zeta = np.empty(3)
    rbox = np.empty(4)
    for k in range(3):
        ey[k] = wheel_rot[k, 1]
        xi[k] = rail_frame[k, 0]
        eta[k] = rail_frame[k, 1]
        zeta[k] = rail_frame[k, 2]
    zy = zeta[0] * ey[0] + zeta[1] * ey[1] + zeta[2] * ey[2]
    nn = 0.0
    for k in range(3):
        e1[k] = -zeta[k] + zy * ey[k]
        nn += e1[k] * e1[k]
    nn = math.sqrt(nn)
    for k in range(3):
        e1[k] /= nn
    e2[0] = e1[1] * ey[2] - e1[2] * ey[1]
    e2[1] = e1[2] * ey[0] - e1[0] * ey[2]
    e2[2] = e1[0] * ey[1] - e1[1] * ey[0]
    rbox[0] = rscan[0, 1]
    rbox[1] = rscan[0, 1]
    rbox[2] = rscan[0, 2]
    rbox[3] = rscan[0, 2]
    for i in range(1, rscan.shape[0]):
        rbox[0] = min(rbox[0], rscan[i, 1])
        rbox[1] = max(rbox[1], rscan[i, 1])
        rbox[2] = min(rbox[2], rscan[i, 2])
        rbox[3] = max(rbox[3], rscan[i, 2])
    return ey, e1, e2, xi, eta, zeta, rbox


@numba.njit(cache=True)
def _brent(fk, fc, tk, tc, rk, rc, rscan, rbox, sgn, e0, r0, wheel_pos, ey, e1, e2, xi, eta, zeta,
           rail_pos, res, a, b, x, fx, vx):
    """Brent minimisation of the gap g(u) on [a, b] from the inner point x (g(x) = fx, rail
    parameter vx); returns (x, fx, vx). Tolerance 1e-8 m in u."""
    w = x
    vv = x
    fw = fx
    fv = fx
    d = 0.0
    e = 0.0
    CG = 0.3819660112501051
    for it in range(60):
        xm = 0.5 * (a + b)
        tol1 = 1e-8
        tol2 = 2.0 * tol1
        if abs(x - xm) <= tol2 - 0.5 * (b - a):
            break
        golden = True
        if abs(e) > tol1:
            r = (x - w) * (fx - fv)
            q = (x - vv) * (fx - fw)
            p = (x - vv) * q - (x - w) * r
            q = 2.0 * (q - r)
            if q > 0.0:
                p = -p
            q = abs(q)
            etemp = e
            e = d
            if not (abs(p) >= abs(0.5 * q * etemp) or p <= q * (a - x) or p >= q * (b - x)):
                d = p / q
                uu = x + d
                if uu - a < tol2 or b - uu < tol2:
                    d = tol1 if xm - x >= 0 else -tol1
                golden = False
        if golden:
            e = (a - x) if x >= xm else (b - x)
            d = CG * e
        if abs(d) >= tol1:
            uu = x + d
        else:
            uu = x + (tol1 if d >= 0 else -tol1)
        fu, vu, ok = _gap(fk, fc, tk, tc, rk, rc, rscan, rbox, uu, sgn, e0, r0, wheel_pos, ey, e1,
                          e2, xi, eta, zeta, rail_pos, res, vx, True)
        if fu <= fx:
            if uu >= x:
                a = x
            else:
                b = x
            vv = w
            fv = fw
            w = x
            fw = fx
            x = uu
            fx = fu
            vx = vu
        else:
            if uu < x:
                a = uu
            else:
                b = uu
            if fu <= fw or w == x:
                vv = w
                fv = fw
                w = uu
                fw = fu
            elif fu <= fv or vv == x or vv == w:
                vv = uu
                fv = fu
    return x, fx, vx


@numba.njit(cache=True)
def _neck_gap(fk, fc, tk, tc, rk, rc, rscan, rbox, sgn, e0, r0, wheel_pos, ey, e1, e2, xi, eta, zeta,
              rail_pos, res, a, b, v):
    """Largest gap between two minima at a < b (golden-section search, to 1e-6 m in u).
    Returns early with the first non-negative gap found."""
    CG = 0.3819660112501051
    c = a + CG * (b - a)
    d = b - CG * (b - a)
    gc, v, ok = _gap_call(fk, fc, tk, tc, rk, rc, rscan, rbox, c, sgn, e0, r0, wheel_pos, ey, e1, e2, xi,
                     eta, zeta, rail_pos, res, v, True)
    gd, v, ok = _gap_call(fk, fc, tk, tc, rk, rc, rscan, rbox, d, sgn, e0, r0, wheel_pos, ey, e1, e2, xi,
                     eta, zeta, rail_pos, res, v, True)
    for it in range(40):
        if gc >= 0.0 or gd >= 0.0 or b - a < 1e-6:
            break
        if gc > gd:
            b = d
            d = c
            gd = gc
            c = a + CG * (b - a)
            gc, v, ok = _gap_call(fk, fc, tk, tc, rk, rc, rscan, rbox, c, sgn, e0, r0, wheel_pos, ey, e1,
                             e2, xi, eta, zeta, rail_pos, res, v, True)
        else:
            a = c
            c = d
            gc = gd
            d = b - CG * (b - a)
            gd, v, ok = _gap_call(fk, fc, tk, tc, rk, rc, rscan, rbox, d, sgn, e0, r0, wheel_pos, ey, e1,
                             e2, xi, eta, zeta, rail_pos, res, v, True)
    return max(gc, gd)


@numba.njit(cache=True)
def _negative_between(fk, fc, tk, tc, rk, rc, rscan, rbox, sgn, e0, r0, wheel_pos, ey, e1, e2, xi,
                      eta, zeta, rail_pos, res, a, b, v):
    """True if the gap is negative at every sample between a < b (at most ``JOIN_SAMPLE``
    apart, as fine as the full scan's subdivided samples next to contact)."""
    n = int(math.ceil((b - a) / JOIN_SAMPLE))
    for m in range(1, n):
        g, v, ok = _gap_call(fk, fc, tk, tc, rk, rc, rscan, rbox, a + (b - a) * m / n, sgn, e0, r0,
                             wheel_pos, ey, e1, e2, xi, eta, zeta, rail_pos, res, v, True)
        if (not ok) or g >= 0.0:
            return False
    return True


@numba.njit(cache=True)
def _fill_row(fk, fc, tk, tc, rk, rc, rscan, rbox, sgn, e0, r0, wheel_pos, ey, e1, e2, xi, eta, zeta,
              rail_pos, res, x, vx, o):
    """Evaluate the stationary point at wheel parameter x and fill the output row o (NF,).
    Returns False (row untouched) when the gap cannot be evaluated there."""
    fu, vu, ok = _gap_call(fk, fc, tk, tc, rk, rc, rscan, rbox, x, sgn, e0, r0, wheel_pos, ey, e1, e2,
                      xi, eta, zeta, rail_pos, res, vx, True)
    if not ok:
        return False
    o[F_ACTIVE] = 1.0
    o[F_DELTA] = -fu
    ry, rz, dry, drz, ddry, ddrz = spline_eval(rk, rc, vu)
    xl = 0.0
    for k in range(3):
        xl += (res[4 + k] - rail_pos[k]) * xi[k]
    for k in range(3):
        o[F_PW + k] = res[4 + k]
        o[F_PR + k] = rail_pos[k] + xl * xi[k] + sgn * ry * eta[k] + rz * zeta[k]
        o[F_N + k] = -res[7 + k]
        o[F_TX + k] = xi[k]
    nx_ = o[F_N]
    ny_ = o[F_N + 1]
    nz_ = o[F_N + 2]
    o[F_TY] = ny_ * xi[2] - nz_ * xi[1]
    o[F_TY + 1] = nz_ * xi[0] - nx_ * xi[2]
    o[F_TY + 2] = nx_ * xi[1] - ny_ * xi[0]
    o[F_KW_ROLL] = res[12] / res[10]
    o[F_KW_LAT] = res[13]
    Lr = math.sqrt(dry * dry + drz * drz)
    o[F_KR_LAT] = -(dry * ddrz - drz * ddry) / (Lr * Lr * Lr)
    o[F_KR_LONG] = 0.0
    o[F_UW] = x
    o[F_YW] = res[14]
    o[F_ZW] = res[15]
    o[F_UR] = vu
    o[F_YR] = ry
    o[F_ZR] = rz
    o[F_ANGLE] = math.atan2(res[2], -res[3])
    o[F_RHO] = res[10]
    o[F_THETA] = math.asin(max(-1.0, min(1.0, res[11])))
    o[F_REGION] = 0.0 if x >= tk[0] else 1.0
    return True


@numba.njit(cache=True)
def _sort_rows(out, n):
    """Order the first n rows of out by decreasing interference (insertion sort); returns how
    many of them have interference (``F_DELTA > 0``)."""
    tmp = np.empty(out.shape[1])
    for i in range(1, n):
        j = i
        while j > 0 and out[j, F_DELTA] > out[j - 1, F_DELTA]:
            for k in range(out.shape[1]):
                tmp[k] = out[j, k]
                out[j, k] = out[j - 1, k]
                out[j - 1, k] = tmp[k]
            j -= 1
    n_found = 0
    for r in range(n):
        if out[r, F_DELTA] > 0.0:
            n_found += 1
    return n_found


@numba.njit(cache=True)
def detect_core(fk, fc, tk, tc, rk, rc, rscan, side_sign, e0, r0,
                wheel_pos, wheel_rot, rail_pos, rail_frame, n_scan, out):
    """Contact detection of one wheel on one rail (full scan); see the module docstring.

    Returns the number of rows with interference (:func:`detect_scan_core` also returns the
    scan's margin).
    """
    n, _ = detect_scan_core(fk, fc, tk, tc, rk, rc, rscan, side_sign, e0, r0, wheel_pos,
                            wheel_rot, rail_pos, rail_frame, n_scan, out)
    return n


@numba.njit(cache=True)
def detect_scan_core(fk, fc, tk, tc, rk, rc, rscan, side_sign, e0, r0,
                     wheel_pos, wheel_rot, rail_pos, rail_frame, n_scan, out):
    """Full scan of one wheel on one rail (:func:`detect_core`) and its margin.

    Returns
    -------
    n : int, rows with interference
    margin : float, the smallest gap [m] of a local minimum of the gap that is not reported in
        ``out`` (a candidate beyond the row count, or one whose row could not be filled), at
        most ``REFINE_GAP`` (minima with larger sampled gaps are no candidates); 0 if such a
        minimum interferes; for two minima of one interference region (only the deeper is
        reported) half their difference in depth, or the depth of the neck between them if
        smaller (the region splits into two contacts when the neck opens). A contact that the rows do not track cannot appear before the
        wheel-rail gap changes by about this much (the adaptive rescan of
        :mod:`railexu.contact.forces`).
    """
    n_rows = out.shape[0]
    for k in range(n_rows):
        for j in range(NF):
            out[k, j] = 0.0
    sgn = side_sign
    ey, e1, e2, xi, eta, zeta, rbox = _frames(wheel_rot, rail_frame, rscan)
    res = np.empty(16)
    u0 = fk[0]
    u1 = tk[tk.shape[0] - 1]
    du = (u1 - u0) / (n_scan - 1)
    # two levels in one loop (one inlined copy of _gap): the n_scan samples first; then the
    # intervals next to contact (a sampled gap below SHOULDER_GAP, and not both ends deeper
    # than NECK_GAP in interference) are subdivided into SUBDIVIDE parts, so that a shallow
    # separate contact (a flange-root shoulder beside a tread contact, say) between two samples
    # is not missed; each subdivided interval is warm-started from its first sample
    g = np.empty(n_scan)
    vs = np.empty(n_scan)
    ns = SUBDIVIDE - 1
    nf_max = n_scan * SUBDIVIDE
    uf = np.empty(nf_max)
    gf = np.empty(nf_max)
    vf = np.empty(nf_max)
    sel = np.empty(n_scan, np.int64)
    n_sel = 0
    n_eval = n_scan
    v = rk[0]
    have = False
    c = 0
    m = 0
    j = 0
    while j < n_eval:
        if j < n_scan:
            u = u0 + j * du
        else:
            c = (j - n_scan) // ns
            m = (j - n_scan) - c * ns + 1
            i = sel[c]
            if m == 1:
                v = vs[i]
                have = g[i] < 0.5 * _BIG
            u = u0 + (i + m / SUBDIVIDE) * du
        gi, v, ok = _gap(fk, fc, tk, tc, rk, rc, rscan, rbox, u, sgn, e0, r0, wheel_pos, ey, e1, e2,
                         xi, eta, zeta, rail_pos, res, v, have)
        have = ok
        if j < n_scan:
            g[j] = gi
            vs[j] = v
            if j == n_scan - 1:
                # the intervals to subdivide, and the samples at their places in (uf, gf, vf)
                nf = 0
                for i in range(n_scan):
                    uf[nf] = u0 + i * du
                    gf[nf] = g[i]
                    vf[nf] = vs[i]
                    nf += 1
                    if (i < n_scan - 1 and min(g[i], g[i + 1]) < SHOULDER_GAP
                            and max(g[i], g[i + 1]) > -NECK_GAP):
                        sel[n_sel] = i
                        n_sel += 1
                        nf += ns
                n_eval = n_scan + n_sel * ns
        else:
            k = sel[c] + c * ns + m
            uf[k] = u
            gf[k] = gi
            vf[k] = v
        j += 1
    nf = n_scan + n_sel * ns
    gmin = _BIG
    for k in range(nf):
        gmin = min(gmin, gf[k])
    # candidates: every discrete local minimum of the samples near contact (and the lowest
    # one), refined by Brent on its two sample intervals
    margin = REFINE_GAP
    cu = np.empty(nf)
    cg = np.empty(nf)
    cv = np.empty(nf)
    ci = np.empty(nf, np.int64)
    nc = 0
    for i in range(1, nf - 1):
        if (gf[i] < 0.5 * _BIG and gf[i] <= gf[i - 1] and gf[i] < gf[i + 1]
                and (gf[i] < REFINE_GAP or gf[i] == gmin)):
            x, fx, vx = _brent(fk, fc, tk, tc, rk, rc, rscan, rbox, sgn, e0, r0, wheel_pos, ey, e1,
                               e2, xi, eta, zeta, rail_pos, res, uf[i - 1], uf[i + 1],
                               uf[i], gf[i], vf[i])
            # one contact per separate interference region: two minima with interference all
            # the way between them (every sample between negative) are one region
            if nc > 0 and fx < 0.0 and cg[nc - 1] < 0.0:
                joined = True
                for m in range(ci[nc - 1], i + 1):
                    if gf[m] >= 0.0:
                        joined = False
                        break
                if joined:
                    # the samples say one region: the largest gap between the two refined
                    # minima (golden-section search of the neck) decides
                    neck = _neck_gap(fk, fc, tk, tc, rk, rc, rscan, rbox, sgn, e0, r0, wheel_pos,
                                     ey, e1, e2, xi, eta, zeta, rail_pos, res, cu[nc - 1], x,
                                     cv[nc - 1])
                    joined = neck < 0.0
                if joined:
                    # the region keeps its deepest minimum: the other one takes over once
                    # their depths cross (each gap changes by the pose bound at most), and
                    # the region splits into two contacts once its neck opens
                    margin = min(margin, 0.5 * abs(fx - cg[nc - 1]), -neck)
                    if fx < cg[nc - 1]:
                        cu[nc - 1] = x
                        cg[nc - 1] = fx
                        cv[nc - 1] = vx
                        ci[nc - 1] = i
                    continue
            if nc > 0 and abs(x - cu[nc - 1]) < 1e-7:
                continue
            cu[nc] = x
            cg[nc] = fx
            cv[nc] = vx
            ci[nc] = i
            nc += 1
    # keep the n_rows deepest candidates (interference first, then the smallest gaps)
    used = np.zeros(nc, np.bool_)
    n_out = 0
    for r in range(min(n_rows, nc)):
        jb = -1
        for c in range(nc):
            if not used[c] and (jb < 0 or cg[c] < cg[jb]):
                jb = c
        used[jb] = True
        if _fill_row(fk, fc, tk, tc, rk, rc, rscan, rbox, sgn, e0, r0, wheel_pos, ey, e1, e2, xi, eta,
                     zeta, rail_pos, res, cu[jb], cv[jb], out[n_out]):
            n_out += 1
        else:
            margin = min(margin, max(cg[jb], 0.0))
    for c in range(nc):
        if not used[c]:
            margin = min(margin, max(cg[c], 0.0))
    return _sort_rows(out, n_out), margin


@numba.njit(cache=True)
def detect_local_core(fk, fc, tk, tc, rk, rc, rscan, side_sign, e0, r0,
                      wheel_pos, wheel_rot, rail_pos, rail_frame, half_width, out):
    """Local refinement of the contacts of the last scan (rows of ``out`` with F_ACTIVE set).

    Each active row's stationary point is searched again by Brent's method on
    ``[u_w - half_width, u_w + half_width]`` about its last wheel parameter ``u_w``
    (no scan); rows whose point moved to the bracket's edge are re-scanned by the
    caller at the next full scan. Returns the number of rows with interference.
    Used inside the Newton iterations of one time step, after a full
    :func:`detect_core` at the first iterate.
    """
    n_rows = out.shape[0]
    sgn = side_sign
    ey, e1, e2, xi, eta, zeta, rbox = _frames(wheel_rot, rail_frame, rscan)
    res = np.empty(16)
    umin = fk[0]
    umax = tk[tk.shape[0] - 1]
    n_out = 0
    for r in range(n_rows):
        if out[r, F_ACTIVE] < 0.5:
            break
        n_out += 1
    for r in range(n_out):
        x0 = out[r, F_UW]
        v0 = out[r, F_UR]
        a = max(umin, x0 - half_width)
        b = min(umax, x0 + half_width)
        fx, vx, ok = _gap_call(fk, fc, tk, tc, rk, rc, rscan, rbox, x0, sgn, e0, r0, wheel_pos, ey, e1, e2,
                          xi, eta, zeta, rail_pos, res, v0, True)
        for j in range(NF):
            out[r, j] = 0.0
        if not ok:
            continue
        x, fx, vx = _brent(fk, fc, tk, tc, rk, rc, rscan, rbox, sgn, e0, r0, wheel_pos, ey, e1, e2,
                           xi, eta, zeta, rail_pos, res, a, b, x0, fx, vx)
        _fill_row(fk, fc, tk, tc, rk, rc, rscan, rbox, sgn, e0, r0, wheel_pos, ey, e1, e2, xi, eta,
                  zeta, rail_pos, res, x, vx, out[r])
    # two points that now lie in one interference region (the neck between them closed) are
    # one contact: keep the deeper
    for r in range(n_out):
        if out[r, F_ACTIVE] < 0.5 or out[r, F_DELTA] <= 0.0:
            continue
        for q in range(r + 1, n_out):
            if out[q, F_ACTIVE] < 0.5 or out[q, F_DELTA] <= 0.0:
                continue
            ua = min(out[r, F_UW], out[q, F_UW])
            ub = max(out[r, F_UW], out[q, F_UW])
            va = out[r, F_UR] if out[r, F_UW] <= out[q, F_UW] else out[q, F_UR]
            # the full scan's rule: one region only if the gap is negative at samples all the
            # way between (then the neck decides); the neck search alone can stop on a
            # negative local maximum between two separate regions
            if (_negative_between(fk, fc, tk, tc, rk, rc, rscan, rbox, sgn, e0, r0, wheel_pos, ey,
                                  e1, e2, xi, eta, zeta, rail_pos, res, ua, ub, va)
                    and _neck_gap(fk, fc, tk, tc, rk, rc, rscan, rbox, sgn, e0, r0, wheel_pos, ey,
                                  e1, e2, xi, eta, zeta, rail_pos, res, ua, ub, va) < 0.0):
                drop = q if out[q, F_DELTA] < out[r, F_DELTA] else r
                out[drop, F_ACTIVE] = 0.0
    # compact: inactive rows to the end, then by decreasing interference
    k = 0
    for r in range(n_out):
        if out[r, F_ACTIVE] > 0.5:
            if k != r:
                for j in range(NF):
                    out[k, j] = out[r, j]
                    out[r, j] = 0.0
            k += 1
    return _sort_rows(out, k)


# ============================================================================ Python API
@dataclass(frozen=True)
class ContactPoint:
    """One wheel-rail contact (all vectors global, SI).

    Parameters
    ----------
    region : str, ``"tread"`` or ``"flange"``
    wheel_point, rail_point : ndarray (3,), contact points on wheel and rail [m]
    normal : ndarray (3,), unit normal, rail outward (towards the wheel)
    delta : float, interference along the normal [m], > 0 penetration
    kappa_wheel_roll, kappa_wheel_lat : float, wheel principal curvatures [1/m], convex +
    kappa_rail_lat, kappa_rail_long : float, rail principal curvatures [1/m], convex +
    u_wheel, u_rail : float, profile parameters [m]
    y_wheel, z_wheel, y_rail, z_rail : float, profile coordinates of the contact [m]
    contact_angle : float, [rad] in the rail profile frame, + towards the flange side
    rho : float, wheel radius at the contact [m]
    theta : float, angle of the contact about the axle from the lowest point [rad]
    t_long, t_lat : ndarray (3,), unit tangents (rolling direction, lateral to the left)
    """

    region: str
    wheel_point: np.ndarray
    rail_point: np.ndarray
    normal: np.ndarray
    delta: float
    kappa_wheel_roll: float
    kappa_wheel_lat: float
    kappa_rail_lat: float
    kappa_rail_long: float
    u_wheel: float
    u_rail: float
    y_wheel: float
    z_wheel: float
    y_rail: float
    z_rail: float
    contact_angle: float
    rho: float
    theta: float
    t_long: np.ndarray
    t_lat: np.ndarray

    @classmethod
    def from_row(cls, region: str, o: np.ndarray) -> "ContactPoint":
        """Build from one row of the :func:`detect_core` output."""
        return cls(region, o[F_PW:F_PW + 3].copy(), o[F_PR:F_PR + 3].copy(), o[F_N:F_N + 3].copy(),
                   float(o[F_DELTA]), float(o[F_KW_ROLL]), float(o[F_KW_LAT]), float(o[F_KR_LAT]),
                   float(o[F_KR_LONG]), float(o[F_UW]), float(o[F_UR]), float(o[F_YW]),
                   float(o[F_ZW]), float(o[F_YR]), float(o[F_ZR]), float(o[F_ANGLE]),
                   float(o[F_RHO]), float(o[F_THETA]), o[F_TX:F_TX + 3].copy(),
                   o[F_TY:F_TY + 3].copy())


@dataclass(frozen=True)
class WheelRailPair:
    """A wheel profile on a rail profile, with the arrays :func:`detect_core` needs.

    Parameters
    ----------
    wheel_profile : Profile, wheel profile (kind ``"wheel"``)
    rail_profile : Profile, rail profile (kind ``"rail"``), origin at the crown point
    side : str or int, ``"left"``/``"right"`` (or 0/1)
    wheelset_geometry : WheelsetGeometry, ``r0`` [m] and ``e0`` [m]
    n_scan : int, number of coarse wheel samples, in [16, 20000] (64 finds every interference
        deeper than 1 um on the test grid of poses; see the module docstring)
    n_rail_scan : int, number of coarse rail samples for the intersection brackets, in [8, 2000]
    flange_slope : float, tread/flange split slope [-] (see :func:`railexu.contact.spline.split_wheel`)
    max_points : int, largest number of contact points reported per wheel, in [1, 8]
    """

    wheel_profile: Profile
    rail_profile: Profile
    side: str = "left"
    wheelset_geometry: WheelsetGeometry = field(default_factory=WheelsetGeometry.standard)
    n_scan: int = 64
    n_rail_scan: int = 48
    flange_slope: float = FLANGE_SLOPE
    max_points: int = MAX_POINTS

    def __post_init__(self):
        if not isinstance(self.wheel_profile, Profile) or self.wheel_profile.kind != "wheel":
            raise ParameterError("WheelRailPair.wheel_profile is invalid: must be a Profile of kind 'wheel'")
        if not isinstance(self.rail_profile, Profile) or self.rail_profile.kind != "rail":
            raise ParameterError("WheelRailPair.rail_profile is invalid: must be a Profile of kind 'rail'")
        check_range("WheelRailPair.n_scan", self.n_scan, 16, 20000)
        check_range("WheelRailPair.n_rail_scan", self.n_rail_scan, 8, 2000)
        check_range("WheelRailPair.max_points", self.max_points, 1, 8)
        sgn = _side_sign(self.side)
        flange, tread, ysplit = split_wheel(self.wheel_profile.points, self.flange_slope)
        fs = ProfileSpline(flange, kind="wheel")
        ts = ProfileSpline(tread, kind="wheel", u0=fs.u_max)
        rs = ProfileSpline(self.rail_profile.points, kind="rail")
        ur = np.linspace(rs.u_min, rs.u_max, int(self.n_rail_scan))
        rscan = np.column_stack([ur, rs.position(ur)])
        object.__setattr__(self, "sign", float(sgn))
        object.__setattr__(self, "y_split", ysplit)
        object.__setattr__(self, "flange_spline", fs)
        object.__setattr__(self, "tread_spline", ts)
        object.__setattr__(self, "rail_spline", rs)
        object.__setattr__(self, "arrays", (fs.knots, fs.coef, ts.knots, ts.coef, rs.knots, rs.coef,
                                            np.ascontiguousarray(rscan)))

    @property
    def e0(self) -> float:
        """Tape-circle half distance [m]."""
        return self.wheelset_geometry.e0

    @property
    def r0(self) -> float:
        """Nominal rolling radius [m]."""
        return self.wheelset_geometry.r0

    def core(self, wheel_pos, wheel_rot, rail_pos, rail_frame, out=None) -> np.ndarray:
        """Run :func:`detect_core` and return its raw ``(max_points, NF)`` output (no validation)."""
        if out is None:
            out = np.zeros((int(self.max_points), NF))
        detect_core(*self.arrays, self.sign, self.e0, self.r0, np.ascontiguousarray(wheel_pos, float),
                    np.ascontiguousarray(wheel_rot, float), np.ascontiguousarray(rail_pos, float),
                    np.ascontiguousarray(rail_frame, float), int(self.n_scan), out)
        return out


def _check_pose(name, a, shape):
    arr = np.asarray(a, dtype=float)
    if arr.shape != shape:
        raise ParameterError(f"{name} has shape {arr.shape}, must be {shape}")
    if not np.all(np.isfinite(arr)):
        raise ParameterError(f"{name} = {arr.tolist()} is invalid: must be finite")
    return arr


def detect(pair: WheelRailPair, wheel_pos, wheel_rot, rail_pos, rail_frame,
           include_gaps: bool = False) -> list[ContactPoint]:
    """Contact points of a wheel on a rail: one per separate contact region, deepest first.

    Parameters
    ----------
    pair : WheelRailPair, profiles, side and wheelset geometry
    wheel_pos : array_like (3,), wheelset centre, global [m]
    wheel_rot : array_like (3,3), wheelset rotation (columns = body axes in global)
    rail_pos : array_like (3,), rail crown point (profile origin), global [m]
    rail_frame : array_like (3,3), rail frame, columns ``xi, eta, zeta`` in global
    include_gaps : bool, also return stationary points with a gap (``delta <= 0``): the local
        minima of the gap nearest to contact, up to ``pair.max_points`` in all

    Returns
    -------
    list of ContactPoint, empty when the wheel does not touch the rail.
    """
    wp = _check_pose("wheel_pos", wheel_pos, (3,))
    wr = _check_pose("wheel_rot", wheel_rot, (3, 3))
    rp = _check_pose("rail_pos", rail_pos, (3,))
    rf = _check_pose("rail_frame", rail_frame, (3, 3))
    for nm, R in (("wheel_rot", wr), ("rail_frame", rf)):
        err = float(np.abs(R.T @ R - np.eye(3)).max())
        if err > 1e-6:
            raise ParameterError(f"{nm} is invalid: must be orthonormal (|R^T R - I| = {err:.3g} > 1e-6)")
    out = pair.core(wp, wr, rp, rf)
    pts = []
    for k in range(out.shape[0]):
        if out[k, F_ACTIVE] == 1.0 and (include_gaps or out[k, F_DELTA] > 0.0):
            pts.append(ContactPoint.from_row(REGIONS[int(out[k, F_REGION])], out[k]))
    return pts
