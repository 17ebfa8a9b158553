"""Wheel kinematics on the design centreline: the contact kinematics part of the coupler.

From the wheelset poses, :class:`WheelKinematics` computes per wheelset the arc length on the
centreline (Newton projection from the previous estimate,
:func:`~railexu.geometry.centreline.centreline_project`), the
lateral offset ``y`` (+ left) and the angle of attack (yaw of the axle against the centreline
frame, + counter-clockwise seen from above), and per wheel ``k = 2 i + side`` the arc length
``s_w = s_ws + sign e0 (e_y . t)`` and the tape-circle centre ``x_ws + sign e0 e_y``
(``sign`` +1 left, -1 right; :mod:`railexu.conventions`).
"""
from __future__ import annotations

import math

import numba
import numpy as np

from ..geometry.centreline import CentrelineData, centreline_eval, centreline_project

__all__ = ["WheelKinematics", "kinematics_core"]


@numba.njit(cache=True)
def kinematics_core(stations, curvature, grade, cant, heading, cant_base, grid, position, tangent,
                    pos, rot, s_ws, e0, s_wheel, y_ws, aoa, wheel_pos):
    """Projection of the wheelsets, wheel arc lengths, lateral offset and angle of attack.

    Parameters
    ----------
    stations, curvature, grade, cant, heading, cant_base, grid, position, tangent :
        the design centreline, ``*data`` of a
        :class:`~railexu.geometry.centreline.CentrelineData` [m, 1/m, -, m, rad, m, m, m, -]
    pos, rot : ndarray (n, 3), (n, 3, 3), wheelset centres [m] and rotation matrices
    s_ws : ndarray (n,), in: previous arc lengths, out: arc lengths of the wheelsets [m]
    e0 : float, tape-circle half distance [m]
    s_wheel, y_ws, aoa, wheel_pos : outputs (2n,) [m], (n,) [m], (n,) [rad], (2n, 3) [m]
    """
    centreline_project(stations, curvature, grade, cant, heading, cant_base, grid, position,
                       tangent, pos, s_ws, 2)
    pc = np.empty(3)
    fr = np.empty((3, 3))
    for i in range(pos.shape[0]):
        centreline_eval(stations, curvature, grade, cant, heading, cant_base, grid, position,
                        tangent, s_ws[i], pc, fr)
        yy = 0.0
        ey_l = 0.0
        ey_t = 0.0
        for k in range(3):
            yy += (pos[i, k] - pc[k]) * fr[k, 1]
            ey_l += rot[i, k, 1] * fr[k, 1]
            ey_t += rot[i, k, 1] * fr[k, 0]
        y_ws[i] = yy
        # yaw from the axle direction (the body x axis spins with the wheel):
        # e_y = -sin(psi) t + cos(psi) l
        aoa[i] = math.atan2(-ey_t, ey_l)
        for sd in range(2):
            sg = 1.0 - 2.0 * sd
            s_wheel[2 * i + sd] = s_ws[i] + sg * e0 * ey_t
            for k in range(3):
                wheel_pos[2 * i + sd, k] = pos[i, k] + sg * e0 * rot[i, k, 1]


class WheelKinematics:
    """Wheelset and wheel kinematics on the centreline (see the module docstring).

    Parameters
    ----------
    centreline : CentrelineData, the design centreline (``alignment.kernel_data``)
    e0 : float, tape-circle half distance [m]
    s_ws0 : array (n,), initial arc lengths of the wheelsets (projection start) [m]

    Attributes
    ----------
    s_ws, y_ws, aoa : ndarray (n,) [m, m, rad]; s_wheel : (2n,) [m]; wheel_pos : (2n, 3) [m]
    """

    def __init__(self, centreline: CentrelineData, e0: float, s_ws0):
        self.centre = centreline
        self.e0 = float(e0)
        self.s_ws = np.array(s_ws0, float)
        n = self.s_ws.size
        self.s_wheel = np.repeat(self.s_ws, 2)
        self.y_ws = np.zeros(n)
        self.aoa = np.zeros(n)
        self.wheel_pos = np.zeros((2 * n, 3))

    def update(self, ws_pos: np.ndarray, ws_rot: np.ndarray) -> None:
        """Update all outputs from the wheelset centres ``(n,3)`` [m] and rotations ``(n,3,3)``."""
        kinematics_core(*self.centre, ws_pos, ws_rot, self.s_ws, self.e0,
                        self.s_wheel, self.y_ws, self.aoa, self.wheel_pos)
