"""Rigid (undeformable) rails for the vehicle coupling.

:class:`RigidRails` implements the :class:`~railexu.cosim.interfaces.RailProvider` protocol
from a :class:`~railexu.geometry.TrackGeometry`: the rail cross-section centres and rail frames
are tabulated once on a fine grid in ``s`` and interpolated in a numba kernel (cubic Hermite
for positions using the tabulated tangent, linear + Gram-Schmidt for frames). Velocities and
angular velocities are zero. (The design centreline itself is evaluated and projected on by
the kernels of :mod:`railexu.geometry.centreline`.)
"""
from __future__ import annotations

import numba
import numpy as np

from .._validate import ParameterError, check_positive

__all__ = ["RigidRails", "hermite_table_eval"]


@numba.njit(cache=True)
def hermite_table_eval(s0, ds, P, D, F, s, pos, frame):
    """Interpolate a table at ``s`` (numba).

    Parameters
    ----------
    s0, ds : float, first station and step of the table [m]
    P : ndarray (n, 3), positions at the stations [m]
    D : ndarray (n, 2, 3), one-sided derivatives dP/ds at the stations, [:, 0] to the
        right (start of an interval), [:, 1] to the left (end of an interval); exact at kinks
        of the cant or curvature diagrams [-]
    F : ndarray (n, 3, 3), frames at the stations (column 0 = unit tangent)
    s : float, query arc length [m] (clamped to the table)
    pos : ndarray (3,), output position [m]
    frame : ndarray (3, 3), output frame
    """
    n = P.shape[0]
    x = (s - s0) / ds
    j = int(np.floor(x))
    if j < 0:
        j = 0
    if j > n - 2:
        j = n - 2
    u = x - j
    if u < 0.0:
        u = 0.0
    if u > 1.0:
        u = 1.0
    h00 = 2 * u ** 3 - 3 * u ** 2 + 1
    h10 = u ** 3 - 2 * u ** 2 + u
    h01 = -2 * u ** 3 + 3 * u ** 2
    h11 = u ** 3 - u ** 2
    for k in range(3):
        pos[k] = (h00 * P[j, k] + h10 * ds * D[j, 0, k] + h01 * P[j + 1, k]
                  + h11 * ds * D[j + 1, 1, k])
    # frame: linear interpolation, then Gram-Schmidt on columns 0 and 1
    for a in range(3):
        for b in range(3):
            frame[a, b] = (1 - u) * F[j, a, b] + u * F[j + 1, a, b]
    n0 = np.sqrt(frame[0, 0] ** 2 + frame[1, 0] ** 2 + frame[2, 0] ** 2)
    for a in range(3):
        frame[a, 0] /= n0
    d = frame[0, 0] * frame[0, 1] + frame[1, 0] * frame[1, 1] + frame[2, 0] * frame[2, 1]
    for a in range(3):
        frame[a, 1] -= d * frame[a, 0]
    n1 = np.sqrt(frame[0, 1] ** 2 + frame[1, 1] ** 2 + frame[2, 1] ** 2)
    for a in range(3):
        frame[a, 1] /= n1
    frame[0, 2] = frame[1, 0] * frame[2, 1] - frame[2, 0] * frame[1, 1]
    frame[1, 2] = frame[2, 0] * frame[0, 1] - frame[0, 0] * frame[2, 1]
    frame[2, 2] = frame[0, 0] * frame[1, 1] - frame[1, 0] * frame[0, 1]


@numba.njit(cache=True)
def _sections_core(s0, ds, P, D, F, side, s, pos, frame):
    for i in range(s.shape[0]):
        hermite_table_eval(s0, ds, P[side[i]], D[side[i]], F[side[i]], s[i], pos[i], frame[i])


def _grid(s_min, s_max, ds):
    """A uniform grid from ``s_min`` to ``s_max`` with a step of at most ``ds`` [m]:
    ``(s (n,), step)`` (:func:`hermite_table_eval` assumes one step for every interval)."""
    n = max(int(np.ceil((s_max - s_min) / ds - 1e-9)), 1) + 1
    step = (s_max - s_min) / (n - 1)
    return np.minimum(s_min + step * np.arange(n), s_max), step


def _table(fun_pos, fun_frame, s):
    """Positions (n, 3), one-sided tangents (n, 2, 3) and frames (n, 3, 3) on the grid ``s``."""
    s_min, s_max = float(s[0]), float(s[-1])
    h = 1e-4
    f0 = fun_pos(s)
    sp1, sp2 = np.minimum(s + h, s_max), np.minimum(s + 2 * h, s_max)
    sm1, sm2 = np.maximum(s - h, s_min), np.maximum(s - 2 * h, s_min)
    Dr = (-3 * f0 + 4 * fun_pos(sp1) - fun_pos(sp2)) / (2 * h)
    Dl = (3 * f0 - 4 * fun_pos(sm1) + fun_pos(sm2)) / (2 * h)
    Dr[-1] = Dl[-1]
    Dl[0] = Dr[0]
    D = np.stack([Dr, Dl], axis=1)
    return np.ascontiguousarray(f0), np.ascontiguousarray(D), np.ascontiguousarray(fun_frame(s))


class RigidRails:
    """Undeformable rails from the track geometry (a :class:`RailProvider`).

    ``sections(side_idx, s)`` returns the rail cross-section centres
    (``crown - crown_height * zeta``, conventions.py), the rail frames
    ``[xi, eta, zeta]``, and zero velocities and angular velocities.

    Parameters
    ----------
    track_geometry : TrackGeometry, alignment and rail layout
    s_min, s_max : float or None, range of the table [m] (None: whole alignment)
    ds : float, largest table step [m] (0.1 m: Hermite position error < 1e-8 m on the case
        study); the step used divides the table's length evenly
    """

    def __init__(self, track_geometry, s_min: float | None = None, s_max: float | None = None,
                 ds: float = 0.1):
        if not hasattr(track_geometry, "rail_centre_position"):
            raise ParameterError("track_geometry is invalid: must be a TrackGeometry "
                                 "(needs rail_centre_position and rail_frame)")
        check_positive("ds", ds, "m")
        al = track_geometry.alignment
        s_min = al.s_min if s_min is None else max(float(s_min), al.s_min)
        s_max = al.s_max if s_max is None else min(float(s_max), al.s_max)
        self.geometry = track_geometry
        Ps, Ds, Fs = [], [], []
        grid, step = _grid(s_min, s_max, ds)
        for side in (0, 1):
            P, D, F = _table(lambda x: track_geometry.rail_centre_position(x, side),
                             lambda x: track_geometry.rail_frame(x, side), grid)
            Ps.append(P)
            Ds.append(D)
            Fs.append(F)
        self.s = grid
        self.s0, self.ds = float(grid[0]), float(step)
        self.P = np.ascontiguousarray(np.stack(Ps))
        self.D = np.ascontiguousarray(np.stack(Ds))
        self.F = np.ascontiguousarray(np.stack(Fs))
        self.crown_height = float(track_geometry.layout.crown_height)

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
        _sections_core(self.s0, self.ds, self.P, self.D, self.F, side, s, pos, fr)
        z = np.zeros((k, 3))
        return pos, fr, z, z.copy()

    def advance(self, t: float, loads) -> None:
        """Advance to time ``t`` [s] under the accepted rail loads (rigid: nothing)."""
        return None
