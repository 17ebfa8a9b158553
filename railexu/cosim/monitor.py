"""Instability detection of a run: the monitor part of the coupler.

:class:`InstabilityMonitor` is fed one :class:`~railexu.cosim.interfaces.StepRecord` per
accepted step and sets ``stop_reason`` at the first of

* non-finite vehicle coordinates;
* a wheel whose tape circle rose more than ``max_rise`` above its nominal height on the rail
  (the flange tip has climbed the rail: derailment);
* a wheel without contact for longer than ``max_lift_time``;
* a wheelset more than ``max_lateral`` off the centreline.
"""
from __future__ import annotations

from dataclasses import dataclass

import math

import numba
import numpy as np

from .._validate import check_positive

__all__ = ["InstabilityLimits", "InstabilityMonitor", "SimulationError", "wheel_checks_core",
           "all_finite_core"]


@numba.njit(cache=True)
def all_finite_core(x):  # pragma: no cover - compiled
    """True when every entry of ``x`` (ndarray (n,)) is finite (numba)."""
    for v in x:
        if not math.isfinite(v):
            return False
    return True


@numba.njit(cache=True)
def wheel_checks_core(wheel_pos, rail_pos, rail_frame, crown_height, r0, n_active, dt,
                      lift_time, max_rise, max_lift_time, rise, y_ws,
                      max_lateral):  # pragma: no cover - compiled
    """Rise and lift time of every wheel, lateral offset of every wheelset; returns the first
    wheel ``k`` beyond a limit of rise or lift time, else ``n + i`` for the first wheelset
    ``i`` beyond the lateral limit (``n`` wheels), else -1.

    Parameters
    ----------
    wheel_pos : ndarray (n, 3), tape-circle centres [m]
    rail_pos : ndarray (n, 3), rail cross-section centres [m]
    rail_frame : ndarray (n, 3, 3), rail frames, columns xi, eta, zeta
    crown_height : float, crown above the section centre along zeta [m]
    r0 : float, nominal rolling radius [m]
    n_active : ndarray (n,) int64, loaded contact points per wheel
    dt : float, the step [s]
    lift_time : ndarray (n,), time without contact so far [s] (updated)
    max_rise, max_lift_time : float, limits [m, s]
    rise : ndarray (n,), output: rise of the tape circle above the crown along zeta, minus
        ``r0`` [m]
    y_ws : ndarray (n_ws,), lateral offsets of the wheelsets from the centreline [m]
    max_lateral : float, limit of ``|y_ws|`` [m]
    """
    first = -1
    for k in range(wheel_pos.shape[0]):
        r = 0.0
        for a in range(3):
            z = rail_frame[k, a, 2]
            r += (wheel_pos[k, a] - rail_pos[k, a] - crown_height * z) * z
        rise[k] = r - r0
        if n_active[k] == 0:
            lift_time[k] += dt
        else:
            lift_time[k] = 0.0
        if first < 0 and (rise[k] > max_rise or lift_time[k] > max_lift_time):
            first = k
    if first < 0:
        for i in range(y_ws.shape[0]):
            if abs(y_ws[i]) > max_lateral:
                return wheel_pos.shape[0] + i
    return first


class SimulationError(RuntimeError):
    """A run became unstable or physically meaningless (derailment, NaN, Newton failure).

    Attributes
    ----------
    result : VehicleRunResult or None, the channels recorded up to the failure
    """

    def __init__(self, message: str, result=None):
        super().__init__(message)
        self.result = result


@dataclass(frozen=True)
class InstabilityLimits:
    """Limits that stop a run with a :class:`SimulationError`.

    Parameters
    ----------
    max_rise : float, largest rise of a wheel above its nominal height on the rail, the
        flange height of S1002 (28 mm): beyond it the flange tip has climbed the rail [m]
    max_lateral : float, largest absolute lateral offset of a wheelset from the centreline [m]
    max_lift_time : float, longest time a wheel may stay without contact [s]
    """
    max_rise: float = 0.028
    max_lateral: float = 0.060
    max_lift_time: float = 0.5

    def __post_init__(self):
        check_positive("max_rise", self.max_rise, "m")
        check_positive("max_lateral", self.max_lateral, "m")
        check_positive("max_lift_time", self.max_lift_time, "s")


class InstabilityMonitor:
    """Stop criteria checked once per accepted step (see the module docstring).

    Parameters
    ----------
    limits : InstabilityLimits or None, None checks only for non-finite coordinates
    r0 : float, nominal rolling radius [m]
    crown_height : float, height of the rail crown above the rail cross-section centre [m]
    n_wheels : int, number of wheels

    Attributes
    ----------
    stop_reason : str or None
    """

    def __init__(self, limits: InstabilityLimits | None, r0: float, crown_height: float,
                 n_wheels: int):
        self.limits = limits
        self.r0 = float(r0)
        self.crown_height = float(crown_height)
        self.stop_reason: str | None = None
        self._lift_time = np.zeros(int(n_wheels))
        self._rise = np.zeros(int(n_wheels))

    def __call__(self, rec) -> None:
        """Check one :class:`~railexu.cosim.interfaces.StepRecord`."""
        lim = self.limits
        t, dt = rec.t, rec.dt
        if self.stop_reason is not None:
            return
        if not rec.finite:
            self.stop_reason = f"non-finite coordinates at t = {t:.4f} s"
            return
        if lim is None:
            return
        rp, rf = rec.rail[0], rec.rail[1]
        rise = self._rise
        n = rise.shape[0]
        k = wheel_checks_core(rec.wheel_pos, rp, rf, self.crown_height, self.r0, rec.n_active,
                              dt, self._lift_time, lim.max_rise, lim.max_lift_time, rise,
                              rec.y_ws, lim.max_lateral)
        if 0 <= k < n:
            i, sd = divmod(int(k), 2)
            if rise[k] > lim.max_rise:
                self.stop_reason = (
                    f"derailment: wheel {('left', 'right')[sd]} of wheelset {i+1} rose "
                    f"{rise[k]*1e3:.1f} mm above its nominal height (limit {lim.max_rise*1e3:.1f} "
                    f"mm, the flange tip) at t = {t:.4f} s, s = {rec.s_ws[i]:.2f} m")
            else:
                self.stop_reason = (
                    f"wheel lift: wheel {('left', 'right')[sd]} of wheelset {i+1} without "
                    f"contact for {self._lift_time[k]:.3f} s (limit {lim.max_lift_time} s) "
                    f"at t = {t:.4f} s")
            return
        if k >= n:
            i = k - n
            self.stop_reason = (
                f"derailment: wheelset {i+1} lateral offset {rec.y_ws[i]*1e3:.1f} mm beyond "
                f"+-{lim.max_lateral*1e3:.0f} mm at t = {t:.4f} s, s = {rec.s_ws[i]:.2f} m")
            return
