"""The adaptive rescan of the contact search against the full scan at every step.

Reference: the full scan of every wheel at every step (``full=True``), itself tested against a
dense search and a brute force in ``test_contact_detection.py`` and
``test_contact_multipoint.py``. The adaptive mode (``full="auto"``) must give the same contact
points and forces along a trajectory that brings the flange into contact (two-point contact
onset), with a sudden lateral jump, while scanning only a small part of the steps.
Geometry: S1002 wheels (EN 13715) on 60E1 rails (EN 13674-1), standard gauge, 1/20.
"""
from __future__ import annotations

import math

import numpy as np
import pytest

from railexu._validate import ParameterError
from railexu.contact.detection import F_ACTIVE, WheelRailPair
from railexu.contact.forces import (O_ACTIVE, O_DELTA, O_REGION, O_UW, RESCAN_FRACTION,
                                    RESCAN_MAX_STEPS, RESCAN_PROFILE_LEVER, SCAN_AGE, SCAN_MARGIN,
                                    ContactModel, WheelRailContact)
from railexu.contact.geometry import WheelsetGeometry, rail_centre_distance
from railexu.contact.profiles import rail_60e1, s1002

H = 0.08          # crown height above the section centre [m]
R0 = 0.46         # nominal rolling radius [m]


def _contact():
    w, r, g = s1002(), rail_60e1(), WheelsetGeometry.standard(R0)
    pairs = [WheelRailPair(w, r, "left", g), WheelRailPair(w, r, "right", g)]
    return WheelRailContact(pairs, ContactModel(), crown_height=H)


def _rails():
    d = rail_centre_distance(1.435, rail_60e1(), 1 / 20)
    frames, centres = [], []
    for sign in (1.0, -1.0):
        a = sign * math.atan(1 / 20)
        c, s = math.cos(a), math.sin(a)
        F = np.array([[1, 0, 0], [0, c, -s], [0, s, c]], dtype=float)
        frames.append(F)
        centres.append(np.array([0.0, sign * d / 2, 0.0]) - H * F[:, 2])
    return np.array(centres), np.array(frames)


def _pose(y, yaw, z):
    c, s = math.cos(yaw), math.sin(yaw)
    R = np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])
    pos = np.array([[0.0, y, z]] * 2)
    rot = np.array([R, R])
    vel = np.array([[30.0, 0.0, 0.0]] * 2)
    om = np.array([R @ np.array([0.0, -30.0 / R0, 0.0])] * 2)
    return pos, rot, vel, om


def test_adaptive_scan_matches_the_full_scan_through_flange_contact():
    """Lateral drift 0 -> 6.7 mm towards the left flange in 2 um steps (10 mm/s at the
    paper's 0.2 ms step; a 0.5 mm jump half-way), yaw oscillating by 2 mrad (period 3000
    steps), the wheelset 50 um into the rails:
    at every step the adaptive mode finds the same number of loaded points per wheel as the
    full scan (the flange contact starts at the same step), at the same places along the wheel
    profile (within 1e-7 m, ten times Brent's tolerance of the detection), with the same forces
    (within 1e-4 of the largest wheel load: the flange's stiffness turns the tolerance into
    force); it scans each wheel at a tenth of the steps at most while only the tread touches."""
    rp, rf = _rails()
    zero = np.zeros((2, 3))
    full, auto = _contact(), _contact()
    z = R0 - 5e-5
    n_steps, n_scans, onset = 0, np.zeros(2, int), {}
    n_tread, n_tread_scans = 0, np.zeros(2, int)
    worst = worst_u = 0.0
    ys = list(np.arange(0.0, 0.0062, 2e-6))
    ys = ys[:1500] + [y + 5e-4 for y in ys[1500:]]
    for k, y in enumerate(ys):
        yaw = 2e-3 * math.sin(2 * math.pi * k / 3000)
        args = (*_pose(y, yaw, z), rp, rf, zero, zero)
        ow_f, reg_f = full.evaluate(*args, full=True)
        ow_f, reg_f = ow_f.copy(), reg_f.copy()
        ow_a, reg_a = auto.evaluate(*args, full="auto")
        scanned = auto.scan[:, SCAN_AGE] == 0.0
        n_scans += scanned
        if y < 4e-3:
            n_tread_scans += scanned
            n_tread += 1
        for w in range(2):
            nf = int(((reg_f[w, :, O_ACTIVE] > 0) & (reg_f[w, :, O_DELTA] > 0)).sum())
            na = int(((reg_a[w, :, O_ACTIVE] > 0) & (reg_a[w, :, O_DELTA] > 0)).sum())
            assert na == nf, f"step {k}, y = {y*1e3:.3f} mm, wheel {w}: {na} points, full scan {nf}"
            flange = bool(np.any((reg_f[w, :, O_DELTA] > 0) & (reg_f[w, :, O_REGION] > 0.5)))
            if flange and w not in onset:
                onset[w] = k
        W = max(1.0, float(np.abs(ow_f[:, 2]).max()))
        worst = max(worst, float(np.abs(ow_a[:, :6] - ow_f[:, :6]).max()) / W)
        on = reg_f[:, :, O_ACTIVE] > 0
        du = np.abs(reg_a[:, :, O_UW] - reg_f[:, :, O_UW])[on]
        worst_u = max(worst_u, float(du.max()) if du.size else 0.0)
        full.commit()
        auto.commit()
        n_steps += 1
    assert 0 in onset, "the left flange never came into contact: the test lost its purpose"
    assert worst < 1e-4, worst
    assert worst_u < 1e-7, worst_u
    # tread contact only (y < 4 mm): a scan every tenth step at most; near the flange the
    # margins shrink (two minima of one region, 1-60 um apart in depth) and the wheel is
    # scanned at most steps there: a quarter of all steps for the left wheel
    assert np.all(n_tread_scans <= n_tread / 10), (n_tread_scans, n_tread)
    assert np.all(n_scans <= n_steps / 4), (n_scans, n_steps)
    # at least one scan per RESCAN_MAX_STEPS
    assert np.all(n_scans >= n_steps // (RESCAN_MAX_STEPS + 1))


def test_adaptive_scan_rescans_after_a_jump_and_rejects_bad_modes():
    """A lateral jump of 2 mm (four times the largest margin) forces a scan at once; an
    unknown ``full`` mode is refused by name."""
    rp, rf = _rails()
    zero = np.zeros((2, 3))
    c = _contact()
    z = R0 - 5e-5
    c.evaluate(*_pose(0.0, 0.0, z), rp, rf, zero, zero, full=True)
    c.commit()
    c.evaluate(*_pose(1e-6, 0.0, z), rp, rf, zero, zero, full="auto")
    assert np.all(c.scan[:, SCAN_AGE] == 1.0)          # refined locally
    c.commit()
    c.evaluate(*_pose(2e-3, 0.0, z), rp, rf, zero, zero, full="auto")
    assert np.all(c.scan[:, SCAN_AGE] == 0.0)          # scanned again
    assert np.all(c.out_reg[:, 0, F_ACTIVE] > 0)
    with pytest.raises(ParameterError, match="full = 'sometimes'"):
        c.evaluate(*_pose(0.0, 0.0, z), rp, rf, zero, zero, full="sometimes")


def _n_loaded(reg):
    return ((reg[:, :, O_ACTIVE] > 0) & (reg[:, :, O_DELTA] > 0)).sum(axis=1)


def _pose_rolled(y, yaw, z, roll):
    pos, rot, vel, om = _pose(y, yaw, z)
    c, s = math.cos(roll), math.sin(roll)
    Rx = np.array([[1.0, 0.0, 0.0], [0.0, c, -s], [0.0, s, c]])
    return pos, np.array([Rx @ r for r in rot]), vel, om


def test_the_scan_margin_bounds_the_pose_change_brute_force():
    """The guarantee the adaptive search rests on, by brute force: after a full scan with
    margin ``m``, a pose change whose bound ``|dy| + |dz| + L (|dyaw| + |droll|)`` stays
    below ``RESCAN_FRACTION m`` leaves the set of loaded points to the local refinement.

    Along a drift towards the left flange (3 -> 8 mm in 5 um, yaw 1 mrad,
    where tread and flange-root contacts meet and split), each pose is scanned, then moved
    by 95 % of the allowed bound along each of the eight directions +-y, +-z, +-yaw, +-roll
    (the rail frames are inclined 1/20, so a lateral move changes the relative offsets by
    ``|cos a| + |sin a|`` of it); the local refinement from the scan's rows must load as many
    points per wheel as a full scan of the moved pose. Two minima of one interference
    region split when the neck between them opens, so the margin of a joined region includes
    the depth of its neck."""
    rp, rf = _rails()
    zero = np.zeros((2, 3))
    base, full = _contact(), _contact()
    z = R0 - 5e-5
    a = math.atan(1 / 20)
    gain = abs(math.cos(a)) + abs(math.sin(a))
    lever = WheelsetGeometry.standard(R0).e0 + R0 + RESCAN_PROFILE_LEVER
    checked, two_point, bad = 0, 0, []
    for y in np.arange(3.0e-3, 8.0e-3, 5.0e-6):
        P = (y, 1e-3, z, 0.0)
        base.evaluate(*_pose_rolled(*P), rp, rf, zero, zero, full=True)
        m = base.scan[:, SCAN_MARGIN].min()
        two_point += int(np.any(_n_loaded(base.out_reg) >= 2))
        lin = 0.95 * RESCAN_FRACTION * m / gain
        ang = 0.95 * RESCAN_FRACTION * m / lever
        for dP in ((lin, 0, 0, 0), (-lin, 0, 0, 0), (0, 0, lin, 0), (0, 0, -lin, 0),
                   (0, ang, 0, 0), (0, -ang, 0, 0), (0, 0, 0, ang), (0, 0, 0, -ang)):
            Q = tuple(p + d for p, d in zip(P, dP))
            args = (*_pose_rolled(*Q), rp, rf, zero, zero)
            base.evaluate(*_pose_rolled(*P), rp, rf, zero, zero, full=True)
            _, reg_l = base.evaluate(*args, full=False)
            _, reg_f = full.evaluate(*args, full=True)
            checked += 1
            if np.any(_n_loaded(reg_l) != _n_loaded(reg_f)):
                bad.append((round(y * 1e3, 3), dP, _n_loaded(reg_l).tolist(),
                            _n_loaded(reg_f).tolist()))
    assert two_point > 10, "no two-point contact on the path: the test lost its purpose"
    assert not bad, (len(bad), checked, bad[:5])
