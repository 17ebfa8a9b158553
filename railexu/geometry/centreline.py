"""Numba kernels of the design centreline: position, frame and projection from plain arrays.

An :class:`~railexu.geometry.alignment.Alignment` owns one :class:`CentrelineData`
(``alignment.kernel_data``): its design diagrams and its position table as plain arrays. The
kernels here take those arrays first, so numba code and hot paths call them as
``centreline_eval(*data, s, pos, frame)``; the alignment's methods ``position``, ``frame``,
``tangent`` and ``project`` call the same kernels (one definition of the maths).

On the station interval ``i`` (``x = s - s_i``, ``L = s_{i+1} - s_i``) the curvature ``kappa``,
the grade ``g`` and the cant ``h`` are linear in ``x`` and the heading is exactly quadratic,
``psi = psi_i + kappa_i x + (kappa_{i+1} - kappa_i) x^2 / (2 L)``. With
``cos theta = sqrt(1 - g^2)``

* ``t = [cos psi cos theta, sin psi cos theta, g]`` (unit tangent, ``s`` the 3-D arc length),
* ``l0 = [-sin psi, cos psi, 0]``, ``n0 = t x l0 = [-g cos psi, -g sin psi, cos theta]``,
* the frame ``[t, l, n]`` is ``[t, l0, n0]`` rolled about ``t`` by the cant roll
  ``phi_c = -asin(h / d)`` (:mod:`railexu.conventions`):
  ``l = cos phi_c l0 + sin phi_c n0``, ``n = -sin phi_c l0 + cos phi_c n0``.

The position is the cubic Hermite interpolant of the table ``(grid, position, tangent)``
(positions integrated from the exact tangent at construction, see
:class:`~railexu.geometry.alignment.Alignment`). The projection of a point ``p`` is Newton on
``f(s) = (p - r(s)) . t(s) = 0`` with ``f' = -1 + (p - r(s)) . t'(s)``,
``t' = [-kappa sin psi cos theta + cos psi c', kappa cos psi cos theta + sin psi c', g']``,
``c' = -g g' / cos theta``. All kernels clamp ``s`` to ``[stations[0], stations[-1]]``.
"""
from __future__ import annotations

import math
from typing import NamedTuple

import numba
import numpy as np

__all__ = ["CentrelineData", "centreline_eval", "centreline_project", "centreline_seed",
           "centreline_positions", "centreline_frames", "centreline_headings"]


class CentrelineData(NamedTuple):
    """The arrays of a design centreline, in the argument order of the kernels (``*data``).

    Built by :class:`~railexu.geometry.alignment.Alignment` (``alignment.kernel_data``); the
    arrays are shared with the alignment and must not be modified.

    Parameters
    ----------
    stations : ndarray (m,), arc lengths of the diagram break points [m], increasing
    curvature : ndarray (m,), horizontal curvature at the stations [1/m]
    grade : ndarray (m,), grade ``dz/ds`` at the stations [-]
    cant : ndarray (m,), cant ``z_right - z_left`` at the stations [m]
    heading : ndarray (m,), heading ``psi`` at the stations [rad]
    cant_base : float, distance converting cant into roll, ``phi_c = -asin(h / d)`` [m]
    grid : ndarray (n,), arc lengths of the position table [m] (every station a grid point)
    position : ndarray (n, 3), centreline positions at the grid points [m]
    tangent : ndarray (n, 3), exact unit tangents at the grid points [-]
    """

    stations: np.ndarray
    curvature: np.ndarray
    grade: np.ndarray
    cant: np.ndarray
    heading: np.ndarray
    cant_base: float
    grid: np.ndarray
    position: np.ndarray
    tangent: np.ndarray


@numba.njit(cache=True)
def _clamp(x, lo, hi):
    return min(max(x, lo), hi)


@numba.njit(cache=True)
def _diagrams(stations, curvature, grade, cant, heading, s):
    """Diagrams at ``s`` (clamped): heading, curvature, grade, d grade/ds, cant."""
    m = stations.size
    s = _clamp(s, stations[0], stations[m - 1])
    i = np.searchsorted(stations, s, side="right") - 1
    i = min(max(i, 0), m - 2)
    L = stations[i + 1] - stations[i]
    x = s - stations[i]
    dk = (curvature[i + 1] - curvature[i]) / L
    psi = heading[i] + curvature[i] * x + 0.5 * dk * x * x
    kappa = curvature[i] + dk * x
    dg = (grade[i + 1] - grade[i]) / L
    g = grade[i] + dg * x
    h = cant[i] + (cant[i + 1] - cant[i]) / L * x
    return psi, kappa, g, dg, h


@numba.njit(cache=True)
def _fill_frame(psi, g, h, cant_base, frame):
    """The canted frame ``[t, l, n]`` (columns) from heading, grade and cant."""
    c = math.cos(psi)
    sn = math.sin(psi)
    cth = math.sqrt(1.0 - g * g)
    r = h / cant_base
    sphi = -r                       # sin(-asin(h/d))
    cphi = math.sqrt(1.0 - r * r)   # cos(-asin(h/d))
    frame[0, 0] = c * cth
    frame[1, 0] = sn * cth
    frame[2, 0] = g
    # l = cphi l0 + sphi n0, n = -sphi l0 + cphi n0
    frame[0, 1] = -cphi * sn - sphi * g * c
    frame[1, 1] = cphi * c - sphi * g * sn
    frame[2, 1] = sphi * cth
    frame[0, 2] = sphi * sn - cphi * g * c
    frame[1, 2] = -sphi * c - cphi * g * sn
    frame[2, 2] = cphi * cth


@numba.njit(cache=True)
def _hermite(grid, position, tangent, s, pos):
    """Cubic Hermite position of the table at ``s`` (clamped)."""
    n = grid.size
    s = _clamp(s, grid[0], grid[n - 1])
    j = np.searchsorted(grid, s, side="right") - 1
    j = min(max(j, 0), n - 2)
    hh = grid[j + 1] - grid[j]
    y = (s - grid[j]) / hh
    y2 = y * y
    y3 = y2 * y
    h00 = 2.0 * y3 - 3.0 * y2 + 1.0
    h10 = (y3 - 2.0 * y2 + y) * hh
    h01 = -2.0 * y3 + 3.0 * y2
    h11 = (y3 - y2) * hh
    for k in range(3):
        pos[k] = (h00 * position[j, k] + h10 * tangent[j, k] + h01 * position[j + 1, k]
                  + h11 * tangent[j + 1, k])


@numba.njit(cache=True)
def centreline_eval(stations, curvature, grade, cant, heading, cant_base, grid, position,
                    tangent, s, pos, frame):
    """Centreline position and canted frame ``[t, l, n]`` at one arc length (numba).

    Parameters
    ----------
    stations, curvature, grade, cant, heading, cant_base, grid, position, tangent :
        the centreline, ``*data`` of a :class:`CentrelineData` [m, 1/m, -, m, rad, m, m, m, -]
    s : float, arc length [m], clamped to ``[stations[0], stations[-1]]``
    pos : ndarray (3,), output centreline position ``r_c(s)`` [m]
    frame : ndarray (3, 3), output frame ``A_c(s)``, columns ``[t, l, n]`` [-]
    """
    psi, kappa, g, dg, h = _diagrams(stations, curvature, grade, cant, heading, s)
    _fill_frame(psi, g, h, cant_base, frame)
    _hermite(grid, position, tangent, s, pos)


@numba.njit(cache=True)
def centreline_seed(stations, curvature, grade, cant, heading, cant_base, grid, position,
                    tangent, points, s):
    """Start values of a projection: the nearest table point of each point (brute force, numba).

    Parameters
    ----------
    stations, curvature, grade, cant, heading, cant_base, grid, position, tangent :
        the centreline, ``*data`` of a :class:`CentrelineData` [m, 1/m, -, m, rad, m, m, m, -]
    points : ndarray (k, 3), points [m]
    s : ndarray (k,), output arc lengths of the nearest grid points [m]
    """
    for q in range(points.shape[0]):
        best = 1e300
        sq = grid[0]
        for j in range(grid.size):
            d2 = ((points[q, 0] - position[j, 0]) ** 2 + (points[q, 1] - position[j, 1]) ** 2
                  + (points[q, 2] - position[j, 2]) ** 2)
            if d2 < best:
                best = d2
                sq = grid[j]
        s[q] = sq


@numba.njit(cache=True)
def centreline_project(stations, curvature, grade, cant, heading, cant_base, grid, position,
                       tangent, points, s, n_iter):
    """Arc lengths of the closest centreline points by Newton from ``s`` (in place, numba).

    Newton on ``(p - r(s)) . t(s) = 0`` (module docstring), the iterates clamped to
    ``[stations[0], stations[-1]]``. From the previous estimate of a moving body two
    iterations reach round-off; from a table point (:func:`centreline_seed`) four.

    Parameters
    ----------
    stations, curvature, grade, cant, heading, cant_base, grid, position, tangent :
        the centreline, ``*data`` of a :class:`CentrelineData` [m, 1/m, -, m, rad, m, m, m, -]
    points : ndarray (k, 3), points [m]
    s : ndarray (k,), in: start values, out: arc lengths of the projections [m]
    n_iter : int, Newton iterations
    """
    s_lo = stations[0]
    s_hi = stations[stations.size - 1]
    pc = np.empty(3)
    for q in range(points.shape[0]):
        si = _clamp(s[q], s_lo, s_hi)
        for _ in range(n_iter):
            psi, kappa, g, dg, h = _diagrams(stations, curvature, grade, cant, heading, si)
            _hermite(grid, position, tangent, si, pc)
            c = math.cos(psi)
            sn = math.sin(psi)
            cth = math.sqrt(1.0 - g * g)
            dc = -g * dg / cth
            d0 = points[q, 0] - pc[0]
            d1 = points[q, 1] - pc[1]
            d2 = points[q, 2] - pc[2]
            f = d0 * c * cth + d1 * sn * cth + d2 * g
            df = (-1.0 + d0 * (-kappa * sn * cth + c * dc) + d1 * (kappa * c * cth + sn * dc)
                  + d2 * dg)
            si = _clamp(si - f / df, s_lo, s_hi)
        s[q] = si


@numba.njit(cache=True)
def centreline_positions(grid, position, tangent, s, pos):
    """Centreline positions at many arc lengths (numba).

    Parameters
    ----------
    grid, position, tangent : the position table of a :class:`CentrelineData` [m, m, -]
    s : ndarray (k,), arc lengths [m], clamped to the table
    pos : ndarray (k, 3), output positions [m]
    """
    for q in range(s.size):
        _hermite(grid, position, tangent, s[q], pos[q])


@numba.njit(cache=True)
def centreline_frames(stations, curvature, grade, cant, heading, cant_base, s, frame):
    """Canted centreline frames ``[t, l, n]`` at many arc lengths (numba).

    Parameters
    ----------
    stations, curvature, grade, cant, heading, cant_base : the diagrams of a
        :class:`CentrelineData` [m, 1/m, -, m, rad, m]
    s : ndarray (k,), arc lengths [m], clamped to ``[stations[0], stations[-1]]``
    frame : ndarray (k, 3, 3), output frames, columns ``[t, l, n]`` [-]
    """
    for q in range(s.size):
        psi, kappa, g, dg, h = _diagrams(stations, curvature, grade, cant, heading, s[q])
        _fill_frame(psi, g, h, cant_base, frame[q])


@numba.njit(cache=True)
def centreline_headings(stations, curvature, grade, cant, heading, s, out):
    """Headings ``psi(s)`` at many arc lengths (numba).

    Parameters
    ----------
    stations, curvature, grade, cant, heading : the diagrams of a :class:`CentrelineData`
        [m, 1/m, -, m, rad]
    s : ndarray (k,), arc lengths [m], clamped to ``[stations[0], stations[-1]]``
    out : ndarray (k,), output headings [rad]
    """
    for q in range(s.size):
        out[q] = _diagrams(stations, curvature, grade, cant, heading, s[q])[0]
