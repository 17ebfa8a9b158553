"""The instability monitor's per-wheel checks against hand-built geometry.

Reference: the rise of a wheel is the height of its tape-circle centre above the rail crown
along the rail's zeta axis, minus the rolling radius (a closed form for a wheel placed by hand
above an inclined rail); the lift time is the sum of the steps without contact.
"""
from __future__ import annotations

import math

import numpy as np

from railexu.cosim.monitor import (InstabilityLimits, InstabilityMonitor, all_finite_core,
                                   wheel_checks_core)

R0, H = 0.43, 0.08


def _rails(n):
    a = math.atan(1 / 20)
    F = np.array([[1, 0, 0], [0, math.cos(a), -math.sin(a)], [0, math.sin(a), math.cos(a)]])
    return np.zeros((n, 3)), np.repeat(F[None], n, axis=0)


def test_rise_and_lift_time_by_hand():
    """Wheel 0 sits 30 mm high along zeta and 5 mm aside along eta (the offset along eta
    does not count), wheel 1 exactly on the crown; wheel 1 has no contact for three steps."""
    rp, rf = _rails(2)
    crown = rp + H * rf[:, :, 2]
    wp = crown + R0 * rf[:, :, 2]
    wp[0] += 0.030 * rf[0, :, 2] + 0.005 * rf[0, :, 1]
    lift = np.zeros(2)
    rise = np.zeros(2)
    y_ws = np.array([0.0])
    for _ in range(3):
        k = wheel_checks_core(wp, rp, rf, H, R0, np.array([1, 0]), 1e-3, lift, 0.028, 0.5, rise,
                              y_ws, 0.05)
    assert np.allclose(rise, [0.030, 0.0], atol=1e-12)
    assert np.allclose(lift, [0.0, 3e-3])
    assert k == 0                       # 30 mm > 28 mm: wheel 0 is the first beyond a limit
    k = wheel_checks_core(wp, rp, rf, H, R0, np.array([1, 1]), 1e-3, lift, 0.031, 0.5, rise,
                          y_ws, 0.05)
    assert k == -1 and lift[1] == 0.0   # contact again: the lift time restarts
    # a wheelset 60 mm off the centreline (limit 50 mm): n_wheels + its index; a wheel beyond
    # its limit comes first
    k = wheel_checks_core(wp, rp, rf, H, R0, np.array([1, 1]), 1e-3, lift, 0.031, 0.5, rise,
                          np.array([-0.06]), 0.05)
    assert k == 2
    k = wheel_checks_core(wp, rp, rf, H, R0, np.array([1, 1]), 1e-3, lift, 0.028, 0.5, rise,
                          np.array([-0.06]), 0.05)
    assert k == 0


def test_all_finite_by_hand():
    """Every entry is checked: one NaN or infinity anywhere is found, also where the sum of
    the entries would be finite (it is not: NaN) or where huge finite entries overflow it."""
    x = np.linspace(-1.0, 1.0, 90)
    assert all_finite_core(x)
    for bad in (np.nan, np.inf, -np.inf):
        for j in (0, 45, 89):
            y = x.copy()
            y[j] = bad
            assert not all_finite_core(y)
    assert all_finite_core(np.array([1.7e308, 1.7e308]))   # finite, although the sum is not


def test_monitor_names_the_wheel():
    """The monitor's message names the wheel and side and the rise in mm."""
    rp, rf = _rails(8)
    crown = rp + H * rf[:, :, 2]
    wp = crown + R0 * rf[:, :, 2]
    wp[3] += 0.029 * rf[3, :, 2]        # wheelset 2, right wheel

    class Rec:
        t, dt, finite = 1.0, 1e-3, True
        wheel_pos, rail = wp, (rp, rf)
        n_active = np.ones(8, np.int64)
        s_ws = np.array([10.0, 7.5, -9.0, -11.5])
        y_ws = np.zeros(4)
    m = InstabilityMonitor(InstabilityLimits(), R0, H, 8)
    m(Rec())
    assert m.stop_reason.startswith("derailment: wheel right of wheelset 2 rose 29.0 mm")


def test_monitor_names_the_wheelset_off_the_centreline():
    """All wheels on their crowns, wheelset 3 at -61 mm against the limit of 60 mm: the
    message names that wheelset and its offset."""
    rp, rf = _rails(8)
    wp = rp + H * rf[:, :, 2] + R0 * rf[:, :, 2]

    class Rec:
        t, dt, finite = 1.0, 1e-3, True
        wheel_pos, rail = wp, (rp, rf)
        n_active = np.ones(8, np.int64)
        s_ws = np.array([10.0, 7.5, -9.0, -11.5])
        y_ws = np.array([0.001, 0.0, -0.061, 0.0])
    m = InstabilityMonitor(InstabilityLimits(max_lateral=0.060), R0, H, 8)
    m(Rec())
    assert m.stop_reason.startswith("derailment: wheelset 3 lateral offset -61.0 mm beyond +-60 mm")
