"""Rigid (undeformable) rails for the vehicle coupling.

:class:`RigidRails` implements the :class:`~railexu.cosim.interfaces.RailProvider` protocol
from a :class:`~railexu.geometry.TrackGeometry`: the rail cross-section centres and rail frames
follow in closed form from the design centreline, evaluated by
:func:`railexu.geometry.centreline.centreline_eval` (the geometry's one centreline kernel), and
the rail layout, as :meth:`TrackGeometry.rail_centre_position` and
:meth:`TrackGeometry.rail_frame` define them (``conventions.py``): with the centreline
``r_c`` and its canted frame ``[t, l, n]``, the side sign ``sg`` (+1 left) and the rail roll
``phi = sg atan(inclination)``,

    eta = cos(phi) l + sin(phi) n,   zeta = -sin(phi) l + cos(phi) n,
    p = r_c + sg d l - h_c zeta

(``d`` half the crown-point distance, ``h_c`` the crown height). Velocities and angular
velocities are zero.
"""
from __future__ import annotations

import math

import numba
import numpy as np

from .._validate import ParameterError
from ..conventions import side_sign
from ..geometry.centreline import centreline_eval

__all__ = ["RigidRails", "rail_sections_core"]


@numba.njit(cache=True)
def rail_sections_core(stations, curvature, grade, cant, heading, cant_base, grid, position,
                       tangent, lateral, crown_height, roll, side, s, pos, frame):
    """Rail cross-section centres and rail frames of the design geometry (numba).

    Parameters
    ----------
    stations, curvature, grade, cant, heading, cant_base, grid, position, tangent :
        the centreline, ``*data`` of a :class:`~railexu.geometry.centreline.CentrelineData`
        [m, 1/m, -, m, rad, m, m, m, -]
    lateral : ndarray (2,), crown point's offset along ``l``, ``sg d``, of the left (0) and
        right (1) rail [m]
    crown_height : float, crown point above the section centre ``h_c`` [m]
    roll : ndarray (2,), rail roll ``phi`` of the left (0) and right (1) rail [rad]
    side : ndarray (k,) int64, 0 left, 1 right
    s : ndarray (k,), arc lengths [m], clamped to the alignment
    pos : ndarray (k, 3), output section centres [m]
    frame : ndarray (k, 3, 3), output rail frames, columns ``[xi, eta, zeta]`` [-]
    """
    c = np.empty(3)
    A = np.empty((3, 3))
    for i in range(s.shape[0]):
        centreline_eval(stations, curvature, grade, cant, heading, cant_base, grid, position,
                        tangent, s[i], c, A)
        j = side[i]
        cp = math.cos(roll[j])
        sp = math.sin(roll[j])
        for k in range(3):
            eta = cp * A[k, 1] + sp * A[k, 2]
            zeta = -sp * A[k, 1] + cp * A[k, 2]
            frame[i, k, 0] = A[k, 0]
            frame[i, k, 1] = eta
            frame[i, k, 2] = zeta
            pos[i, k] = c[k] + lateral[j] * A[k, 1] - crown_height * zeta


class RigidRails:
    """Undeformable rails from the track geometry (a :class:`RailProvider`).

    ``sections(side_idx, s)`` returns the rail cross-section centres
    (``crown - crown_height * zeta``, conventions.py), the rail frames
    ``[xi, eta, zeta]``, and zero velocities and angular velocities (module docstring).

    Parameters
    ----------
    track_geometry : TrackGeometry, alignment and rail layout
    """

    def __init__(self, track_geometry):
        if not hasattr(track_geometry, "rail_centre_position"):
            raise ParameterError("track_geometry is invalid: must be a TrackGeometry "
                                 "(needs rail_centre_position and rail_frame)")
        lay = track_geometry.layout
        self.geometry = track_geometry
        self._cl = tuple(track_geometry.alignment.kernel_data)
        sg = np.array([side_sign(0), side_sign(1)])
        self._lateral = sg * float(lay.half_distance)
        self._roll = sg * math.atan(float(lay.inclination))
        self.crown_height = float(lay.crown_height)

    def sections(self, side_idx, s):
        """Rail cross-section states at the wheels.

        Parameters
        ----------
        side_idx : array_like (k,) int, 0 left, 1 right
        s : array_like (k,), arc lengths [m]

        Returns
        -------
        pos (k,3) [m], frame (k,3,3), vel (k,3) [m/s], omega (k,3) [rad/s]
        """
        side = np.ascontiguousarray(side_idx, dtype=np.int64)
        s = np.ascontiguousarray(s, dtype=float)
        k = s.shape[0]
        pos = np.empty((k, 3))
        fr = np.empty((k, 3, 3))
        rail_sections_core(*self._cl, self._lateral, self.crown_height, self._roll, side, s, pos, fr)
        z = np.zeros((k, 3))
        return pos, fr, z, z.copy()

    def advance(self, t: float, loads) -> None:
        """Advance to time ``t`` [s] under the accepted rail loads (rigid: nothing)."""
        return None
