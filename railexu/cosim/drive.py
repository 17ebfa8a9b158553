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

__all__ = ["SpeedDrive", "drive_tangent_core", "drive_force_core"]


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


@numba.njit(cache=True)
def drive_force_core(q, qt, j, p_ref, s, tg, load, k, c, s0, speed, t, stations, curvature,
                     grade, cant, heading, cant_base, grid, position, tangent):
    """The PD force of the drive on a body whose position is ``p_ref + q[j:j+3]`` and whose
    velocity is ``qt[j:j+3]`` (module docstring; one numba call).

    Parameters
    ----------
    q, qt : ndarray, coordinates [m] and velocities [m/s] holding the body's translation
    j : int, index of the body's first translation coordinate in ``q`` and ``qt``
    p_ref : ndarray (3,), reference position added to ``q[j:j+3]`` [m]
    s : ndarray (1,), the body's arc length [m], in: the last estimate, out: updated
    tg : ndarray (3,), output: unit tangent of the centreline at ``s`` [-]
    load : ndarray (3,), output: the global drive force ``f tg`` [N]
    k : float, stiffness of the loop [N/m]
    c : float, damping of the loop [N s/m]
    s0 : float, arc length of the body at ``t = 0`` [m]
    speed : float, target speed [m/s]
    t : float, time [s]
    stations, curvature, grade, cant, heading, cant_base, grid, position, tangent :
        the centreline, ``*data`` of a :class:`~railexu.geometry.centreline.CentrelineData`

    Returns
    -------
    float, the force along the tangent ``f = k (s0 + speed t - s) + c (speed - v . tg)`` [N]
    """
    p = np.empty((1, 3))
    for a in range(3):
        p[0, a] = p_ref[a] + q[j + a]
    drive_tangent_core(p, s, tg, stations, curvature, grade, cant, heading, cant_base, grid,
                       position, tangent)
    sdot = qt[j] * tg[0] + qt[j + 1] * tg[1] + qt[j + 2] * tg[2]
    f = k * (s0 + speed * t - s[0]) + c * (speed - sdot)
    for a in range(3):
        load[a] = f * tg[a]
    return f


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
        self._tg = np.zeros(3)
        self._load = np.zeros(3)
        self._zero = np.zeros(3)

    def force(self, p: np.ndarray, v: np.ndarray, t: float) -> np.ndarray:
        """Global drive force on the car body [N] at position ``p`` [m], velocity ``v`` [m/s],
        time ``t`` [s] (an array of the drive, overwritten by the next call)."""
        return self.force_at(np.asarray(p, float), np.asarray(v, float), 0, self._zero, t)

    def force_at(self, q, qt, j: int, p_ref, t: float) -> np.ndarray:
        """:meth:`force` of the car body at ``p = p_ref + q[j:j+3]`` [m],
        ``v = qt[j:j+3]`` [m/s] (:func:`drive_force_core`).

        Parameters
        ----------
        q, qt : ndarray, the vehicle's coordinates [m] and velocities [m/s]
        j : int, the car body's first translation coordinate
        p_ref : ndarray (3,), its reference position [m]
        t : float, time [s]
        """
        self.force_value = drive_force_core(q, qt, j, p_ref, self.s_cb, self._tg, self._load,
                                            self.k, self.c, self.s_cb0, self.speed, float(t),
                                            *self.centre)
        return self._load
