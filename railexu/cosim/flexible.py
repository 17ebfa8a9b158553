"""Flexible rails for the vehicle: the FE track as a rail provider of the co-simulation.

Forward-stepping co-simulation scheme (one step ``t_n -> t_{n+1} = t_n + h``)
-----------------------------------------------------------------------------
1. **Vehicle step (Exudyn, implicit generalized-alpha).** At every Newton
   iteration the contact of the 8 wheels is evaluated on the current iterate
   of the vehicle against the rails in the state of the *last completed track
   step* ``(u_n, v_n)`` (zero-order hold), through the track's rail
   interpolation (paper eqs. 12-14). The contact forces act on the wheelsets
   inside the Newton iterations (DESIGN pitfall 1).
2. **Exchange.** When the vehicle step is accepted, the final contact forces
   (eq. 15: force and transport moment at the rail cross-section centres) are
   turned into nodal loads with the shape functions (eq. 16).
3. **Track step (Newmark, gamma = 1/2, beta = 1/4).** The track advances to
   ``t_{n+1}`` with those loads at the end of the step.

Order of accuracy: each subsystem is integrated to second order, but the
rail state seen by the vehicle lags by one step (``u_n`` used at
``t_{n+1}``), an explicit (Gauss-Seidel, vehicle-first) coupling whose
splitting error is ``O(h)`` per unit time: the scheme is **first-order** in
``h`` overall. The lag is small against the contact interference (the rail
moves by ``v_rail h``, about 1e-6 m at h = 2e-4 s, against about 1e-4 m), but
the Hertzian stiffness turns it into force: on the paper's C1 case the
curve-window RMS of the outer wheel's Q above 10 Hz is 1085, 1115 and 1130 N at
h = 0.2, 0.1 and 0.05 ms (first order; limit about 1145 N), while the means
change by less than 0.02 %.

``predictor="secant"`` (a named option; ``"none"`` is the paper's scheme) lets the
vehicle see the rails at the linear extrapolation of the last two track states,
``u_{n+1} ~ 2 u_n - u_{n-1}`` (velocities: ``v_n``). The extrapolation of the
displacement from the last two states, not from ``u_n + h v_n``: the average-
acceleration Newmark's velocities of the stiff rail modes ring from step to step
and made that predictor first order again (1189, 1155, 1151 N). With the secant
the same RMS is 1181 and 1159 N at 0.2 and 0.1 ms (halving the step changes it
by 1.8 %, against 2.7 % for the paper's scheme); the extrapolation from
accelerations, ``u_n + h v_n + h^2 a_n / 2``, diverges. On the S2 and S6 rails it
is no better (halving the step changes the RMS of Q by 5.7 and 3.5 % with it,
1.9 and 3.4 % without): there the rails' higher modes, not the lag alone, set the
error at 0.2 ms. On a one-mass vehicle bouncing on the track from a consistent start (the
coupler's tests) the paper's scheme is first order and the secant second order in ``h``. It
costs one copy of the window's displacements per step.

The track is advanced on a moving window (:class:`railexu.fem.WindowedNewmark`)
that spans the vehicle plus ``margin`` metres on either side; it is moved ahead
in chunks as the vehicle runs.
"""
from __future__ import annotations

import time

import numba
import numpy as np

from .._validate import ParameterError, check_choice, check_positive
from ..case import RAIL_PREDICTORS
from ..fem.solvers import static_solve
from ..fem.window import WindowedNewmark, window_dof_core
from ..track.model import TrackModel, loads_sparse_core

__all__ = ["FlexibleRails", "track_loads_core"]


@numba.njit(cache=True)
def track_loads_core(tab, dofs, side_s0, side_off, side_cnt, sides, s, force, moment, lo, hi,
                     margin, s_lo, s_hi, i0, i1, f_idx, f_val):  # pragma: no cover - compiled
    """The accepted loads of a step into a background track step's load buffers, in one call
    (numba): returns their number ``m`` (``f_idx[:m]``, the dof in the numbering of the
    window ``[i0, i1)``, :func:`railexu.fem.window.window_dof_core`; ``f_val[:m]``, the values
    of :func:`railexu.track.model.loads_sparse_core` [N, N m]), or -1 when a wheel's arc
    length needs a window move (closer than ``margin`` to the window's ends ``lo``, ``hi``)
    or lies outside the track ``[s_lo, s_hi]`` [m], or a dof outside the window (the buffers
    are then undefined and the caller takes the checked path).

    Parameters
    ----------
    tab, dofs, side_s0, side_off, side_cnt : the track's rail interpolation tables
        (:attr:`railexu.track.model.TrackModel.section_tables`)
    sides : ndarray (k,) int64, 0 left / 1 right
    s : ndarray (k,), arc lengths of the loaded sections [m]
    force, moment : ndarray (k, 3), global force [N] and moment [N m] on the sections
    lo, hi, margin, s_lo, s_hi : float, the window's ends, the margin, the track's ends [m]
    i0, i1 : int, the window's dof range
    f_idx, f_val : outputs, the background step's load buffers (>= 18 k entries)
    """
    if 18 * s.size > f_idx.size:
        return -1
    s_min = s[0]
    s_max = s[0]
    for q in range(1, s.size):
        s_min = min(s_min, s[q])
        s_max = max(s_max, s[q])
    if s_min - margin < lo or s_max + margin > hi or s_min < s_lo or s_max > s_hi:
        return -1
    m = loads_sparse_core(tab, dofs, side_s0, side_off, side_cnt, sides, s, force, moment,
                          f_idx, f_val)
    if not window_dof_core(f_idx[:m], i0, i1, f_idx[:m]):
        return -1
    return m



class FlexibleRails:
    """The FE track as the vehicle's rail provider (forward-stepping co-simulation).

    Parameters
    ----------
    track : TrackModel, the assembled FE track
    dt : float, time step shared with the vehicle [s]
    margin : float, track length kept moving behind the rear wheel and ahead of the
        leading wheel [m]; the static deflection of the paper's track decays as
        exp(-1.5 x / m), so 8 m leaves 6e-6 of it outside (on the paper's C1 case 8 m instead
        of 12 m changes the curve-window RMS of the wheel forces above 10 Hz by 0.03 %, that of
        the straight window by 0.2 %, for a 12 % cheaper track step)
    chunk : float, extra length ahead by which the window is moved each time [m]
    predictor : {"none", "secant"}, the rail state the vehicle sees during a step: the last
        completed track state (the paper's forward stepping) or the secant extrapolation of
        the last two to the end of the step (module docstring)
    background : bool, run each track step in a background thread
        (:meth:`railexu.fem.WindowedNewmark.step_sparse` with ``wait=False``) while the
        vehicle starts its next step; the rail state is waited for where it is read
        (:meth:`sections`, ``u``, ``v``). Bit-identical to the step run in place.
    """

    def __init__(self, track: TrackModel, dt: float, margin: float = 8.0, chunk: float = 8.0,
                 predictor: str = "none", background: bool = False):
        check_positive("dt", dt, "s")
        check_choice("predictor", predictor, RAIL_PREDICTORS)
        check_positive("margin", margin, "m")
        check_positive("chunk", chunk, "m")
        self.track = track
        self.dt = float(dt)
        self.margin = float(margin)
        self.chunk = float(chunk)
        self.crown_height = float(track.geometry.layout.crown_height)
        node = track.dofmap.free // 6
        self._dof_s = np.asarray(track.mesh.node_s, float)[node]
        if np.any(np.diff(self._dof_s) < -1e-9):
            raise ParameterError("track dof are not numbered along the track: the moving window needs them so")
        self.n = track.n_free
        self.integ: WindowedNewmark | None = None
        self.background = bool(background)
        self._u = np.zeros(self.n)
        self._v = np.zeros(self.n)
        self._pending: bool | None = None   # a background step runs (value: the window moved)
        self.track_seconds = 0.0
        self.n_track_steps = 0
        self.s_range = (track.s_lo, track.s_hi)
        self.predictor = predictor
        self._seen = (self._u, self._v)   # the rail state the vehicle sees
        self._u_prev = self._u
        self._share: tuple = (None, ())

    # ---------------------------------------------------------------- state
    @property
    def u(self) -> np.ndarray:
        """Displacements of the free dof after the last step (n,) [m, rad]."""
        self._sync()
        return self._u

    @property
    def v(self) -> np.ndarray:
        """Velocities of the free dof after the last step (n,) [m/s, rad/s]."""
        self._sync()
        return self._v

    def _sync(self) -> None:
        """Wait for the background track step (if one runs) and complete it."""
        if self._pending is None:
            return
        t0 = time.perf_counter()
        moved = self._pending
        self._pending = None
        self._u, self._v = self.integ.u, self.integ.v
        if self.predictor != "none":
            self._extrapolate(moved)
        self.track_seconds += time.perf_counter() - t0

    def share_worker(self, loop=None, extra: tuple = ()) -> None:
        """Let the background thread serve other jobs between the track's steps
        (:meth:`railexu.fem.WindowedNewmark.share_worker`; kept for the windows of later
        :meth:`static_equilibrium` calls).

        Parameters
        ----------
        loop : numba dispatcher or None, the worker loop ``loop(ctl, max_idle, track, *extra)``
        extra : tuple, its further arguments
        """
        self._share = (loop, tuple(extra))
        if self.integ is not None:
            self._sync()
            self.integ.share_worker(*self._share)

    @property
    def worker_alive(self) -> bool:
        """True while a background thread runs the track's steps."""
        return self.integ is not None and self.integ.worker_alive

    def close(self) -> None:
        """Finish the last track step and stop the background thread (if any)."""
        self._sync()
        if self.integ is not None:
            self.integ.close()

    def _extrapolate(self, moved: bool) -> None:
        """The rail state seen during the next step (``predictor``); only the window's dof
        move, the held dof outside it are seen as they are."""
        if self.predictor == "none":
            self._seen = (self._u, self._v)
            return
        up = self._seen[0]
        if moved or up is self._u:
            up = self._u.copy()
        i0, i1 = self.integ.window
        np.subtract(2.0 * self._u[i0:i1], self._u_prev[i0:i1], out=up[i0:i1])
        self._seen = (up, self._v)

    # ---------------------------------------------------------------- set-up
    def _dof_range(self, s_lo: float, s_hi: float) -> tuple[int, int]:
        s_lo = max(s_lo, self.track.s_lo)
        s_hi = min(s_hi, self.track.s_hi)
        i0 = int(np.searchsorted(self._dof_s, s_lo, "left"))
        i1 = int(np.searchsorted(self._dof_s, s_hi, "right"))
        return i0, max(i1, i0 + 1)

    def _window_for(self, s_min: float, s_max: float) -> tuple[float, float]:
        return s_min - self.margin, s_max + self.margin + self.chunk

    def static_equilibrium(self, sides, s, forces, moments) -> np.ndarray:
        """Set the track in static equilibrium under section loads; returns ``u`` (free dof).

        Parameters
        ----------
        sides : (k,) int, 0 left / 1 right
        s : (k,) centreline arc lengths of the loaded sections [m]
        forces, moments : (k, 3) global loads on the rail section centres [N, N m]
        """
        self.close()
        f = np.zeros(self.n)
        self.track.add_loads_batch(f, sides, s, forces, moments)
        self._u = static_solve(self.track.K, f)
        self._v = np.zeros(self.n)
        s = np.asarray(s, float)
        lo, hi = self._window_for(s.min(), s.max())
        self.integ = WindowedNewmark(self.track.M, self.track.C, self.track.K, self.dt,
                                     self._dof_range(lo, hi))
        self.integ.share_worker(*self._share)
        self.integ.initialise(self._u, self._v, f)
        self._win_s = (lo, hi)
        self._u, self._v = self.integ.u, self.integ.v
        self._u_prev = self._u.copy()
        self._extrapolate(True)
        return self._u

    # ---------------------------------------------------------------- RailProvider
    def sections(self, side_idx, s):
        """Rail cross-section centres at ``(side, s)`` in the last completed track state.

        Parameters
        ----------
        side_idx : (k,) int, 0 left / 1 right
        s : (k,) centreline arc lengths [m]

        Returns
        -------
        position (k,3) [m], frame (k,3,3), velocity (k,3) [m/s], omega (k,3) [rad/s]
        """
        self._sync()
        u, v = self._seen
        return self.track.rail_sections_batch(side_idx, s, u, v, check=False)

    @property
    def section_tables(self) -> tuple:
        """The rail interpolation tables of the track, the first arguments of
        :func:`railexu.track.model.rail_sections_core` (for the coupler's compiled
        evaluation, :mod:`railexu.cosim.fused`)."""
        return self.track.section_tables

    def section_state(self) -> tuple:
        """``(u, v)``: the rail state :meth:`sections` interpolates, the last completed track
        state (or its extrapolation, ``predictor``) [m, rad], [m/s, rad/s]; waits for the
        background step."""
        self._sync()
        return self._seen

    def advance(self, t: float, loads) -> None:
        """Advance the track one step with the vehicle's accepted contact loads.

        Parameters
        ----------
        t : float, time at the end of the step [s]
        loads : RailLoads, force and moment on the rail section centres (global)
        """
        if self.integ is None:
            raise ParameterError("FlexibleRails: call static_equilibrium() before stepping")
        self._sync()
        t0 = time.perf_counter()
        s = loads.s
        integ = self.integ
        bufs = integ.load_buffers() if self.background else None
        lo, hi = self._win_s
        m = -1
        if bufs is not None:
            # the loads straight into the background step's buffers, in one compiled call
            # (the same kernels as the checked path below; -1 sends a window move, a wheel
            # off the track or a dof outside the window there)
            integ.wait()
            m = track_loads_core(*self.track.section_tables, loads.sides, s, loads.force,
                                 loads.moment, lo, hi, self.margin, self.track.s_lo,
                                 self.track.s_hi, *integ.window, *bufs)
        moved = False
        if m < 0:
            s_min, s_max = float(s.min()), float(s.max())
            if s_min - self.margin < lo or s_max + self.margin > hi:
                lo, hi = self._window_for(s_min, s_max)
                integ.move(*self._dof_range(lo, hi))
                self._win_s = (lo, hi)
                moved = True
            if s_min < self.track.s_lo or s_max > self.track.s_hi:
                raise ParameterError(f"a wheel at s = {s_min:.2f}..{s_max:.2f} m left the FE "
                                     f"track [{self.track.s_lo:.2f}, {self.track.s_hi:.2f}] m")
            # the loads enter as a few (dof, value) pairs: no full-length vector, no scan of
            # the dof outside the window
            idx, val = self.track.loads_sparse(loads.sides, s, loads.force, loads.moment,
                                               check=False)
        if self.predictor != "none":
            i0, i1 = integ.window
            self._u_prev[i0:i1] = self._u[i0:i1]
        if m >= 0:
            integ.post_loaded(m)
        else:
            integ.step_sparse(idx, val, wait=not self.background)
        self.n_track_steps += 1
        self._pending = moved
        self.track_seconds += time.perf_counter() - t0
        if not self.background:
            self._sync()
