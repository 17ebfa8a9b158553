"""Track centreline from the design diagrams (curvature, cant, grade along s).

The design diagrams are piecewise linear in the centreline arc length ``s``.
The heading ``psi(s) = heading + int kappa ds`` is then exactly piecewise
quadratic and the grade angle ``theta(s) = asin(g(s))``; the unit tangent is

``t(s) = [cos psi cos theta, sin psi cos theta, sin theta]``

so that ``s`` is the true (3-D) arc length and ``kappa`` the rate of change of
the heading per unit arc length. The position ``r(s) = start + int t ds`` is
integrated once, at construction, with 6-point Gauss-Legendre on a fine grid
(at most ``table_step`` long, every design station a grid point); between grid
points the position is a cubic Hermite interpolant using the exact tangent.
For a 500 m circle with a 2 m grid the interpolation error is of the order of
``h^4 kappa^3 / 384 ~ 1e-10 m`` (far below 1 mm per km).

Frames follow :mod:`railexu.conventions`: ``A_c = [t, l, n]`` with ``l`` the
left lateral direction in the canted running plane, rolled about ``t`` by
``phi_c = -asin(h / d)`` (``d = cant_base``).

The diagrams and the table are the alignment's
:class:`~railexu.geometry.centreline.CentrelineData` (``kernel_data``); positions, frames and
projections are evaluated by the numba kernels of :mod:`railexu.geometry.centreline`, which
the co-simulation's hot paths call directly.
"""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from .._validate import (ParameterError, check_finite, check_increasing,
                         check_positive)
from .centreline import (CentrelineData, centreline_frames, centreline_headings,
                         centreline_positions, centreline_project, centreline_seed)

__all__ = ["Alignment", "case_study_alignment", "roll_frames"]

_GL_X, _GL_W = np.polynomial.legendre.leggauss(6)


def roll_frames(frames: np.ndarray, phi: np.ndarray) -> np.ndarray:
    """Rotate frames ``[t, l, n]`` about their first column by ``phi``.

    Parameters
    ----------
    frames : ndarray (n, 3, 3), columns [t, l, n] (local -> global)
    phi : ndarray (n,), roll angle about t [rad], right-handed

    Returns
    -------
    ndarray (n, 3, 3), ``frames @ Rx(phi)``.
    """
    c = np.cos(phi)[:, None]
    s = np.sin(phi)[:, None]
    out = np.empty_like(frames)
    out[:, :, 0] = frames[:, :, 0]
    out[:, :, 1] = c * frames[:, :, 1] + s * frames[:, :, 2]
    out[:, :, 2] = -s * frames[:, :, 1] + c * frames[:, :, 2]
    return out


@dataclass(frozen=True, eq=False)
class Alignment:
    """Design centreline of a track.

    Parameters
    ----------
    stations : array_like (m,), arc lengths of the diagram break points [m], strictly increasing
    curvature : array_like (m,), horizontal curvature at the stations [1/m] (+ = left-hand curve)
    cant : array_like (m,), cant (cross-level) ``z_right - z_left`` at the stations [m]
    grade : array_like (m,), grade ``dz/ds`` at the stations [-]
    start : tuple of 3 float, position of the centreline at ``stations[0]`` [m]
    heading : float, heading angle at ``stations[0]`` from +x, counter-clockwise [rad]
    cant_base : float, distance used to convert cant into roll, ``phi_c = -asin(h/d)`` [m]
    min_radius : float, smallest allowed horizontal radius ``1/|kappa|`` [m] (150 m mainline default)
    table_step : float, largest step of the internal position table [m]
    """

    stations: np.ndarray
    curvature: np.ndarray
    cant: np.ndarray
    grade: np.ndarray
    start: tuple = (0.0, 0.0, 0.0)
    heading: float = 0.0
    cant_base: float = 1.740
    min_radius: float = 150.0
    table_step: float = 2.0
    _data: CentrelineData = field(default=None, init=False, repr=False, compare=False)

    def __post_init__(self):
        st = check_increasing("stations", self.stations, "m")
        n = st.size
        arrs = {}
        for name in ("curvature", "cant", "grade"):
            a = np.asarray(getattr(self, name), dtype=float)
            if a.ndim == 0:
                a = np.full(n, float(a))
            if a.shape != (n,):
                raise ParameterError(
                    f"{name} has {a.size} values but stations has {n}: they must have equal lengths")
            check_finite(name, a)
            arrs[name] = a
        check_positive("cant_base", self.cant_base, "m")
        check_positive("min_radius", self.min_radius, "m")
        check_positive("table_step", self.table_step, "m")
        check_finite("heading", self.heading, "rad")
        start = np.asarray(self.start, dtype=float)
        if start.shape != (3,):
            raise ParameterError(f"start = {self.start!r} is invalid: must be 3 coordinates [m]")
        check_finite("start", start, "m")
        kmax = np.max(np.abs(arrs["curvature"]))
        if kmax > 1.0 / self.min_radius:
            i = int(np.argmax(np.abs(arrs["curvature"])))
            raise ParameterError(
                f"curvature = {arrs['curvature'][i]:.6g} at station {st[i]:.6g} m is invalid: radius "
                f"{1.0 / kmax:.6g} m is below min_radius = {self.min_radius:.6g} m; |curvature| must "
                f"lie in [0, {1.0 / self.min_radius:.6g}] [1/m]")
        if np.any(np.abs(arrs["cant"]) >= self.cant_base):
            i = int(np.argmax(np.abs(arrs["cant"])))
            raise ParameterError(
                f"cant = {arrs['cant'][i]:.6g} at station {st[i]:.6g} m is invalid: |cant| must lie in "
                f"[0, {self.cant_base:.6g}) [m] (cant_base)")
        if np.any(np.abs(arrs["grade"]) >= 0.2):
            i = int(np.argmax(np.abs(arrs["grade"])))
            raise ParameterError(
                f"grade = {arrs['grade'][i]:.6g} at station {st[i]:.6g} m is invalid: must lie in "
                f"(-0.2, 0.2) [-]")
        object.__setattr__(self, "stations", st.copy())
        for k, a in arrs.items():
            object.__setattr__(self, k, a.copy())
        object.__setattr__(self, "start", tuple(float(x) for x in start))
        object.__setattr__(self, "_data", self._build_data())

    # ------------------------------------------------------------------ construction
    @classmethod
    def case_study(cls, **kw) -> "Alignment":
        """The reference paper's case-study track (Section 5, Figure 12).

        Straight -50..115 m, transition 115..195 m (curvature and cant linear),
        left circle R = 500 m with cant 0.160 m 195..315 m, transition
        315..395 m, straight to 460 m. No grade.

        Parameters
        ----------
        **kw : forwarded to :class:`Alignment` (e.g. ``cant_base`` [m])
        """
        st = [-50.0, 115.0, 195.0, 315.0, 395.0, 460.0]
        k = 1.0 / 500.0
        return cls(stations=st, curvature=[0, 0, k, k, 0, 0],
                   cant=[0, 0, 0.160, 0.160, 0, 0], grade=[0.0] * 6, **kw)

    @classmethod
    def straight(cls, s_min: float, s_max: float, **kw) -> "Alignment":
        """A straight, level track from ``s_min`` to ``s_max`` [m]."""
        return cls(stations=[s_min, s_max], curvature=[0, 0], cant=[0, 0], grade=[0, 0], **kw)

    def _build_data(self) -> CentrelineData:
        st, k = self.stations, self.curvature
        # heading at the stations: the exact integral of the piecewise linear curvature
        psi_n = self.heading + np.concatenate(
            [[0.0], np.cumsum(0.5 * (k[:-1] + k[1:]) * np.diff(st))])
        diag = (st, k, self.grade, self.cant, psi_n, float(self.cant_base))
        grid = [st[:1]]
        for a, b in zip(st[:-1], st[1:]):
            m = max(1, int(np.ceil((b - a) / self.table_step)))
            grid.append(np.linspace(a, b, m + 1)[1:])
        g = np.concatenate(grid)
        # Gauss-Legendre integration of the exact tangent on each grid interval
        a, b = g[:-1], g[1:]
        mid, half = 0.5 * (a + b), 0.5 * (b - a)
        sq = (mid[:, None] + half[:, None] * _GL_X[None, :]).ravel()
        fq = np.empty((sq.size, 3, 3))
        centreline_frames(*diag, sq, fq)
        tq = fq[:, :, 0].reshape(a.size, _GL_X.size, 3)
        inc = half[:, None] * np.einsum("q,iqk->ik", _GL_W, tq)
        pos = np.vstack([np.zeros(3), np.cumsum(inc, axis=0)]) + np.asarray(self.start)
        fg = np.empty((g.size, 3, 3))
        centreline_frames(*diag, g, fg)
        return CentrelineData(*diag, grid=g, position=np.ascontiguousarray(pos),
                              tangent=np.ascontiguousarray(fg[:, :, 0]))

    @property
    def kernel_data(self) -> CentrelineData:
        """The centreline arrays for the kernels of :mod:`railexu.geometry.centreline`.

        Numba code and hot paths call e.g. ``centreline_eval(*alignment.kernel_data, s, pos,
        frame)``; :meth:`position`, :meth:`frame` and :meth:`project` use the same kernels.
        """
        return self._data

    # ------------------------------------------------------------------ diagrams
    @property
    def s_min(self) -> float:
        """First station [m]."""
        return float(self.stations[0])

    @property
    def s_max(self) -> float:
        """Last station [m]."""
        return float(self.stations[-1])

    @property
    def length(self) -> float:
        """Length of the alignment [m]."""
        return self.s_max - self.s_min

    def _s(self, s) -> np.ndarray:
        s = np.atleast_1d(np.asarray(s, dtype=float))
        check_finite("s", s, "m")
        tol = 1e-9 * max(1.0, self.length)
        if s.size and (s.min() < self.s_min - tol or s.max() > self.s_max + tol):
            bad = s[(s < self.s_min - tol) | (s > self.s_max + tol)][0]
            raise ParameterError(
                f"s = {bad:.6g} is invalid: must lie in [{self.s_min:.6g}, {self.s_max:.6g}] [m]")
        return s

    def curvature_at(self, s) -> np.ndarray:
        """Horizontal curvature ``kappa(s)`` [1/m], piecewise linear.

        Parameters
        ----------
        s : float or array_like, arc length [m]
        """
        return np.interp(self._s(s), self.stations, self.curvature)

    def cant_at(self, s) -> np.ndarray:
        """Cant ``h(s)`` [m] (``z_right - z_left``), piecewise linear.

        Parameters
        ----------
        s : float or array_like, arc length [m]
        """
        return np.interp(self._s(s), self.stations, self.cant)

    def grade_at(self, s) -> np.ndarray:
        """Grade ``g(s) = dz/ds`` [-], piecewise linear.

        Parameters
        ----------
        s : float or array_like, arc length [m]
        """
        return np.interp(self._s(s), self.stations, self.grade)

    def heading_at(self, s) -> np.ndarray:
        """Heading ``psi(s)`` [rad]: exact integral of the piecewise linear curvature.

        Parameters
        ----------
        s : float or array_like, arc length [m]
        """
        s = np.ascontiguousarray(self._s(s))
        out = np.empty(s.size)
        centreline_headings(*self._data[:5], s, out)
        return out

    # ------------------------------------------------------------------ geometry
    def position(self, s) -> np.ndarray:
        """Centreline position ``r_c(s)`` [m], shape (n, 3).

        Cubic Hermite interpolant of the table (exact tangents at the grid points).

        Parameters
        ----------
        s : float or array_like, arc length [m]
        """
        s = np.ascontiguousarray(self._s(s))
        out = np.empty((s.size, 3))
        d = self._data
        centreline_positions(d.grid, d.position, d.tangent, s, out)
        return out

    def tangent(self, s) -> np.ndarray:
        """Exact unit tangent ``t(s)``, shape (n, 3).

        Parameters
        ----------
        s : float or array_like, arc length [m]
        """
        return np.ascontiguousarray(self.frame(s)[:, :, 0])

    def frame(self, s) -> np.ndarray:
        """Centreline frames ``A_c(s) = [t, l, n]`` (columns), shape (n, 3, 3).

        ``l`` is rolled by ``phi_c = -asin(h/d)`` out of the horizontal plane
        (:mod:`railexu.geometry.centreline`).

        Parameters
        ----------
        s : float or array_like, arc length [m]
        """
        s = np.ascontiguousarray(self._s(s))
        out = np.empty((s.size, 3, 3))
        centreline_frames(*self._data[:6], s, out)
        return out

    def cant_roll(self, s) -> np.ndarray:
        """Roll of the running plane ``phi_c = -asin(h/d)`` [rad].

        Parameters
        ----------
        s : float or array_like, arc length [m]
        """
        return -np.arcsin(self.cant_at(s) / self.cant_base)

    def project(self, points, s_guess=None, n_iter: int = 4) -> np.ndarray:
        """Arc length of the closest centreline point of each point (vectorised).

        Seeds from the nearest table point (brute force over the table, or
        ``s_guess``), then Newton on the tangent condition
        ``(p - r(s)) . t(s) = 0``; the result is clipped to ``[s_min, s_max]``
        (:func:`~railexu.geometry.centreline.centreline_project`).

        Parameters
        ----------
        points : array_like (n, 3) or (3,), positions [m]
        s_guess : array_like (n,) or None, starting arc lengths [m]
        n_iter : int, Newton iterations (4 give machine precision near the track)

        Returns
        -------
        ndarray (n,), arc lengths [m]
        """
        p = np.atleast_2d(np.asarray(points, dtype=float))
        if p.shape[-1] != 3:
            raise ParameterError(f"points has shape {p.shape}: must be (n, 3) [m]")
        p = np.ascontiguousarray(p)
        out = np.empty(p.shape[0])
        if s_guess is None:
            centreline_seed(*self._data, p, out)
        else:
            out[:] = np.broadcast_to(np.asarray(s_guess, dtype=float), (p.shape[0],))
        centreline_project(*self._data, p, out, int(n_iter))
        return out


def case_study_alignment(**kw) -> Alignment:
    """The reference paper's case-study alignment; see :meth:`Alignment.case_study`.

    Parameters
    ----------
    **kw : forwarded to :class:`Alignment`
    """
    return Alignment.case_study(**kw)
