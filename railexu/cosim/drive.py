"""The drive of the leading car body: a PD speed controller along the centreline.

``F = k_d (s_ref(t) - s_cb) + c_d (v - s_cb_dot)`` with ``s_ref = s_cb(0) + v t``, acting on
the leading car body along the centreline tangent at the body: it acts like the coupler of a
locomotive pulling the vehicle (or train) at constant speed; the wheelsets have no traction
torque, so their longitudinal creep forces stay small (only the rolling resistance). The gains
are those of a critically damped oscillator of the whole mass ``M`` at ``f_d``:
``k_d = M (2 pi f_d)^2``, ``c_d = 2 M (2 pi f_d)``. The coupler samples it once per time step
(at the step's first evaluated Newton iterate) and holds the force over the step's later
iterates, as a digital controller would: the loop (0.3 Hz) is slow against the vehicle's step.
"""
from __future__ import annotations

import math

import numba
import numpy as np

from .._validate import check_nonnegative, check_positive
from ..geometry.centreline import CentrelineData, centreline_eval, centreline_project

__all__ = ["SpeedDrive", "drive_tangent_core"]


@numba.njit(cache=True)
def drive_tangent_core(p, s, tg, stations, curvature, grade, cant, heading, cant_base, grid,
                       position, tangent):
    """Arc length and centreline tangent at a body (one numba call for the drive).

    Parameters
    ----------
    p : ndarray (1, 3), the body's position [m]
    s : ndarray (1,), arc length of the closest centreline point [m], in: the last estimate,
        out: updated by two Newton iterations (``centreline_project``)
    tg : ndarray (3,), output unit tangent of the centreline at ``s`` [-]
    stations, curvature, grade, cant, heading, cant_base, grid, position, tangent :
        the centreline, ``*data`` of a :class:`~railexu.geometry.centreline.CentrelineData`
    """
    centreline_project(stations, curvature, grade, cant, heading, cant_base, grid, position,
                       tangent, p, s, 2)
    pc = np.empty(3)
    fr = np.empty((3, 3))
    centreline_eval(stations, curvature, grade, cant, heading, cant_base, grid, position,
                    tangent, s[0], pc, fr)
    for i in range(3):
        tg[i] = fr[i, 0]


class SpeedDrive:
    """PD speed drive (see the module docstring).

    Parameters
    ----------
    centreline : CentrelineData, the design centreline (``alignment.kernel_data``)
    mass : float, total driven mass ``M`` [kg]
    speed : float, target speed [m/s]; 0 disables the drive
    s0 : float, initial arc length of the driven car body [m]
    frequency : float, natural frequency ``f_d`` of the PD loop [Hz]

    Attributes
    ----------
    force_value : float, the last drive force along the tangent [N]
    """

    def __init__(self, centreline: CentrelineData, mass: float, speed: float, s0: float,
                 frequency: float = 0.3):
        check_nonnegative("speed", speed, "m/s")
        check_positive("drive_frequency", frequency, "Hz")
        check_positive("mass", mass, "kg")
        self.centre = centreline
        self.speed = float(speed)
        w = 2 * math.pi * frequency
        self.k = mass * w * w
        self.c = 2.0 * mass * w
        self.on = speed > 0.0
        self.s_cb = np.array([float(s0)])
        self.s_cb0 = float(s0)
        self.force_value = 0.0

    def force(self, p: np.ndarray, v: np.ndarray, t: float) -> np.ndarray:
        """Global drive force on the car body [N] at position ``p`` [m], velocity ``v`` [m/s],
        time ``t`` [s]."""
        tg = np.empty(3)
        drive_tangent_core(p.reshape(1, 3), self.s_cb, tg, *self.centre)
        sdot = float(v @ tg)
        f = (self.k * (self.s_cb0 + self.speed * t - self.s_cb[0])
             + self.c * (self.speed - sdot))
        self.force_value = f
        return f * tg
