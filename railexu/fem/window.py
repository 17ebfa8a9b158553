"""Newmark on a moving window of the dof: only the structure near the load moves.

A long track under a vehicle responds only within some tens of metres of the
wheels: the static deflection of a beam on an elastic foundation decays as
``exp(-beta x)`` (``beta ~ 1.5 1/m`` for the paper's track, so ``1e-7`` of the
peak 10 m away) and the track's damping absorbs the waves. The
:class:`WindowedNewmark` integrator therefore advances only a contiguous range
of dof ``[i0, i1)`` (the dof are numbered along the track), with the dof
outside held at their last displacement, at rest. Their coupling to the window
enters as the constant load ``-K_wo u_o``. When the load approaches an edge,
:meth:`WindowedNewmark.move` re-centres the window: the new window's matrices
are sliced and ``K_eff`` refactorised (tens of ms, a few dozen times a run),
and the state of the overlap is carried over; dof entering the window start
from their held state.

The scheme is exact (identical to :class:`~railexu.fem.solvers.Newmark` on the
whole structure) while the held dof are truly at rest; its error is the
response that would have reached beyond the window edges.
"""
from __future__ import annotations

import time

import numba
import numpy as np
import scipy.sparse as sp

from .._validate import ParameterError, check_positive
from .background import (ARG, DONE, POSTED, BackgroundWorker, idle_or_exit, load_acquire,
                         store_release)
from .solvers import Newmark, _ldl_finish_core, _ldl_history_part

__all__ = ["WindowedNewmark", "track_history_part", "track_finish_job", "serve_track_step",
           "window_dof_core", "HISTORY_CHUNKS"]

#: pieces of each pass of a track step's history (:func:`track_history_part`, a few us each):
#: a worker loop may serve other jobs between two of them
HISTORY_CHUNKS = 24


@numba.njit(cache=True)
def window_dof_core(idx, i0, i1, out):  # pragma: no cover - compiled
    """``out[:m] = idx - i0`` (the window's numbering of the ``m = idx.size`` dof; ``out`` may
    be ``idx``); False (``out`` undefined) when a dof lies outside ``[i0, i1)`` (numba)."""
    for k in range(idx.size):
        if idx[k] < i0 or idx[k] >= i1:
            return False
        out[k] = idx[k] - i0
    return True


@numba.njit(cache=True)
def track_history_part(track, p, k, n_chunks):  # pragma: no cover - compiled
    """Part ``k`` of the part of the next track step known before its load, from the window
    state ``st[p]``: :func:`~railexu.fem.solvers._ldl_history_part` (with the constant load
    ``base``), cut into ``2 n_chunks + 2`` parts run in order from ``k = 0``; returns the next
    part, -1 after the last. ``track`` is the tuple of the window's arrays that a worker loop
    receives (:meth:`WindowedNewmark.share_worker`)."""
    (indptr, indices, m_data, c_data, m_diag, c_diag, mirror, Lp, Li, Lx, d_inv, perm, iperm,
     c, base, st, h, y, f_idx, f_val, w1, w2, work, u, v, a, i0) = track
    return _ldl_history_part(indptr, indices, m_data, c_data, m_diag, c_diag, mirror, Lp, Li,
                             Lx, perm, c, st[p, 0], st[p, 1], st[p, 2], base, w1, w2, h, y, k,
                             n_chunks)


@numba.njit(cache=True)
def track_finish_job(ctl, track, done):  # pragma: no cover - compiled
    """The posted track step ``done + 1`` (the history of ``st[done % 2]`` complete): one
    Newmark step from the window state ``st[done % 2]`` (rows u, v, a) to the other one,
    with the load ``f_val[:m]`` on the window dof ``f_idx[:m]``, ``m = ctl[ARG]``
    (:func:`~railexu.fem.solvers._ldl_finish_core`); the new state is written into the
    window ``[i0, i0 + nw)`` of the full-length ``u, v, a`` and the job published. Returns
    ``done + 1``."""
    (indptr, indices, m_data, c_data, m_diag, c_diag, mirror, Lp, Li, Lx, d_inv, perm, iperm,
     c, base, st, h, y, f_idx, f_val, w1, w2, work, u, v, a, i0) = track
    nw = st.shape[2]
    p = done % 2
    q = 1 - p
    m = load_acquire(ctl, ARG)
    _ldl_finish_core(Lp, Li, Lx, d_inv, perm, iperm, c, st[p, 0], st[p, 1], st[p, 2], y,
                     f_idx, f_val, m, work, st[q, 0], st[q, 1], st[q, 2])
    for i in range(nw):
        u[i0 + i] = st[q, 0, i]
        v[i0 + i] = st[q, 1, i]
        a[i0 + i] = st[q, 2, i]
    store_release(ctl, DONE, done + 1)
    return done + 1


@numba.njit(cache=True)
def serve_track_step(ctl, track, done, part):  # pragma: no cover - compiled
    """One poll of a worker loop for a posted track step.

    If the caller posted job ``done + 1``: the rest of the history of ``st[done % 2]``, its
    parts from ``part`` on (:func:`track_history_part`, :data:`HISTORY_CHUNKS` pieces per
    pass; -1: complete), then the step (:func:`track_finish_job`). Returns ``(done + 1, 0)``:
    the next step's history is due from its first part, for the loop to compute while the
    caller goes on. Without a posted job: ``(done, part)``.
    """
    if load_acquire(ctl, POSTED) == done:
        return done, part
    while part >= 0:
        part = track_history_part(track, done % 2, part, HISTORY_CHUNKS)
    return track_finish_job(ctl, track, done), 0


@numba.njit(cache=True, nogil=True)
def _background_step_loop(ctl, max_idle, track):  # pragma: no cover - compiled
    """The background worker's loop (:class:`~railexu.fem.background.BackgroundWorker`):
    the track's steps (:func:`serve_track_step`) and, between them, the next step's history
    piece by piece."""
    done = load_acquire(ctl, DONE)
    # the next part of the history of st[done % 2] (-1: done); an int64, not the literal 0,
    # which numba's type inference would compile the callees for once more
    part = np.int64(0)
    idle = 0
    while True:
        d, part = serve_track_step(ctl, track, done, part)
        if d != done:
            done = d
            idle = 0
        elif part >= 0:
            part = track_history_part(track, done % 2, part, HISTORY_CHUNKS)
            idle = 0
        else:
            idle += 1
            r = idle_or_exit(ctl, idle, max_idle)
            if r >= 0:
                return r


class _BackgroundStep:
    """The window integrator's steps in a background thread: its own double-buffered copy of
    the window's state, the load buffers ``f_idx``, ``f_val`` (room for one value per window
    dof) and the worker running ``loop(ctl, max_idle, track, *extra)``."""

    def __init__(self, w: Newmark, base, u, v, a, i0: int, loop=None, extra: tuple = ()):
        n = w.n
        self.st = np.empty((2, 3, n))
        self.st[0, 0], self.st[0, 1], self.st[0, 2] = w.u, w.v, w.a
        self.f_idx = np.zeros(n, np.int64)
        self.f_val = np.zeros(n)
        fac = w._factor
        self.track = (*w._mc, *fac._f, fac.iperm, w.c, base, self.st, np.empty(n), np.empty(n),
                      self.f_idx, self.f_val, np.empty(n), np.empty(n), np.empty(n), u, v, a, i0)
        self.worker = BackgroundWorker(_background_step_loop if loop is None else loop,
                                       (self.track, *extra), name="railexu-track-step")

    def hand_back(self, w: Newmark) -> None:
        """The final state to the window's integrator (after the worker closed)."""
        p = self.worker.posted % 2
        w.u, w.v, w.a = (self.st[p, 0].copy(), self.st[p, 1].copy(), self.st[p, 2].copy())


class WindowedNewmark:
    """Newmark (gamma, beta) on the dof window ``[i0, i1)`` of ``M a + C v + K u = f``.

    Implements the :class:`~railexu.fem.solvers.TimeIntegrator` interface on
    the full dof vector: ``u``, ``v``, ``a`` are full-length arrays, updated
    in place on the window at every step.

    Parameters
    ----------
    M, C, K : scipy sparse matrices (n, n) on the free dof, mass [kg], damping [N s/m],
        stiffness [N/m]; ``C`` may be None
    dt : float, time step [s]
    window : (int, int), first and one-past-last dof of the initial window
    gamma, beta : float, Newmark parameters [-]
    solver : str, factorisation passed to :class:`~railexu.fem.solvers.Newmark`
    """

    def __init__(self, M, C, K, dt: float, window: tuple[int, int], gamma: float = 0.5,
                 beta: float = 0.25, solver: str = "auto"):
        check_positive("dt", dt, "s")
        self.M = sp.csr_matrix(M)
        self.C = None if C is None else sp.csr_matrix(C)
        self.K = sp.csr_matrix(K)
        self.n = self.K.shape[0]
        self.dt, self.gamma, self.beta, self.solver = float(dt), float(gamma), float(beta), solver
        self._u = np.zeros(self.n)
        self._v = np.zeros(self.n)
        self._a = np.zeros(self.n)
        self.t = 0.0
        self.n_steps = 0
        self.n_moves = 0
        self.move_seconds = 0.0
        self._w = None
        self._bg: _BackgroundStep | None = None
        self._loop: tuple = (None, ())
        #: time the caller waited for background steps to finish [s]
        self.wait_seconds = 0.0
        self.window = (0, 0)
        self.move(*window)

    # ------------------------------------------------------------------ state
    @property
    def u(self) -> np.ndarray:
        """Displacements of all dof (n,) [m, rad] (waits for a background step)."""
        self.wait()
        return self._u

    @property
    def v(self) -> np.ndarray:
        """Velocities of all dof (n,) [m/s, rad/s] (waits for a background step)."""
        self.wait()
        return self._v

    @property
    def a(self) -> np.ndarray:
        """Accelerations of all dof (n,) [m/s^2, rad/s^2] (waits for a background step)."""
        self.wait()
        return self._a

    def wait(self) -> None:
        """Return once the step running in the background (:meth:`step_sparse` with
        ``wait=False``) has finished; at once if none runs."""
        bg = self._bg
        if bg is not None and bg.worker.busy:
            t0 = time.perf_counter()
            bg.worker.wait()
            self.wait_seconds += time.perf_counter() - t0

    @property
    def worker_alive(self) -> bool:
        """True while a background thread runs the steps."""
        return self._bg is not None and self._bg.worker.alive

    def close(self) -> None:
        """Stop the background thread (if any): the state is handed back to the window's
        integrator. Steps may follow; a later background step starts a new thread."""
        bg = self._bg
        if bg is None:
            return
        self._bg = None
        bg.worker.close()
        bg.hand_back(self._w)

    def share_worker(self, loop=None, extra: tuple = ()) -> None:
        """Run the background steps with another worker loop, which may serve other jobs
        between the track's steps (its thread would idle there otherwise).

        Parameters
        ----------
        loop : numba dispatcher or None, compiled with ``nogil=True``,
            ``loop(ctl, max_idle, track, *extra) -> int``: it polls
            :func:`serve_track_step` for the posted steps, computes the pending history's
            parts (:func:`track_history_part`) and serves its other jobs between them, and
            returns as
            :func:`~railexu.fem.background.idle_or_exit` says; ``track`` is the tuple of the
            window's arrays. None: the window's own loop (the track's steps only).
        extra : tuple, the loop's further arguments
        """
        self.close()
        self._loop = (loop, tuple(extra))

    # ------------------------------------------------------------------
    def move(self, i0: int, i1: int) -> None:
        """Set the active window to the dof ``[i0, i1)``.

        The state of the overlap is kept; dof that leave the window are held
        at their displacement with zero velocity and acceleration.

        Parameters
        ----------
        i0, i1 : int, first and one-past-last dof of the window [-]
        """

        i0, i1 = int(i0), int(i1)
        if not (0 <= i0 < i1 <= self.n):
            raise ParameterError(f"window = ({i0}, {i1}) is invalid: must satisfy 0 <= i0 < i1 <= {self.n}")
        if (i0, i1) == self.window:
            return
        self.close()
        t0 = time.perf_counter()
        if self._w is not None:  # write back and hold the dof that leave
            j0, j1 = self.window
            keep = np.zeros(self.n, dtype=bool)
            keep[i0:i1] = True
            out = np.arange(j0, j1)[~keep[j0:j1]]
            self._v[out] = 0.0
            self._a[out] = 0.0
        sl = slice(i0, i1)
        Mw, Kw = self.M[sl, sl], self.K[sl, sl]
        Cw = None if self.C is None else self.C[sl, sl]
        w = Newmark(Mw, Cw, Kw, self.dt, self.gamma, self.beta, self.solver)
        # constant coupling load of the held dof outside the window
        outside = np.ones(self.n, dtype=bool)
        outside[sl] = False
        uo = np.where(outside, self._u, 0.0)
        self._f_couple = -(self.K[sl, :] @ uo)
        w.initialise(self._u[sl].copy(), self._v[sl].copy(), None, a0=self._a[sl].copy(), t0=self.t)
        self._w = w
        self.window = (i0, i1)
        self.n_moves += 1
        self.move_seconds += time.perf_counter() - t0

    @property
    def factor_method(self) -> str:
        """Name of the factorisation used on the window."""
        return self._w.factor_method

    def initialise(self, u0=None, v0=None, f0=None, a0=None, t0: float = 0.0) -> None:
        """Set the full state; the window's acceleration follows from equilibrium unless given.

        Parameters
        ----------
        u0, v0 : ndarray (n,) or None, displacement [m, rad] and velocity [m/s, rad/s]
        f0 : ndarray (n,) or None, load at t0 [N, N m]
        a0 : ndarray (n,) or None, acceleration [m/s^2, rad/s^2]
        t0 : float, initial time [s]
        """
        self.close()
        z = np.zeros(self.n)
        self._u = z.copy() if u0 is None else np.array(u0, dtype=float)
        self._v = z.copy() if v0 is None else np.array(v0, dtype=float)
        self.t = float(t0)
        i0, i1 = self.window
        sl = slice(i0, i1)
        outside = np.ones(self.n, dtype=bool)
        outside[sl] = False
        self._f_couple = -(self.K[sl, :] @ np.where(outside, self._u, 0.0))
        fw = self._f_couple.copy()
        if f0 is not None:
            fw += np.asarray(f0, dtype=float)[sl]
        aw = None if a0 is None else np.asarray(a0, dtype=float)[sl]
        self._w.initialise(self._u[sl].copy(), self._v[sl].copy(), fw, a0=aw, t0=self.t)
        self._a = z.copy() if a0 is None else np.array(a0, dtype=float)
        self._a[sl] = self._w.a
        self.n_steps = 0

    def _write_back(self) -> None:
        i0, i1 = self.window
        self._u[i0:i1] = self._w.u
        self._v[i0:i1] = self._w.v
        self._a[i0:i1] = self._w.a
        self.t = self._w.t
        self.n_steps += 1

    def step(self, f_next=None) -> None:
        """Advance one ``dt`` with the full load vector ``f_next`` (n,) [N, N m] at the end of the step.

        Loads outside the window are rejected: they would be lost.
        """
        self.close()
        i0, i1 = self.window
        f = self._f_couple.copy()
        if f_next is not None:
            f_next = np.asarray(f_next, dtype=float)
            if np.any(f_next[:i0]) or np.any(f_next[i1:]):
                raise ParameterError(f"load outside the active window ({i0}, {i1}): move the window first")
            f += f_next[i0:i1]
        self._w.step(f)
        self._write_back()

    def step_sparse(self, idx, values, wait: bool = True) -> None:
        """Advance one ``dt`` with a load on a few dof (full numbering; repeats summed).

        Parameters
        ----------
        idx : array_like of int, dof indices [-]
        values : array_like of float, loads [N, N m]
        wait : bool, False runs the step in a background thread (:mod:`railexu.fem.background`)
            and returns at once; reading ``u``, ``v``, ``a``, the next step, a window move or
            :meth:`wait` waits for it. The thread computes the next step's part that does not
            depend on its load (:func:`~railexu.fem.solvers._ldl_history_core`) ahead, so the
            caller waits only for the load's part. Both ways run the same compiled
            computation, so the results are bit-identical. Needs the LDL^T factorisation
            (``factor_method == "qdldl"``); with another one the step runs here.
        """
        self.wait()
        i0, i1 = self.window
        idx = np.ascontiguousarray(idx, dtype=np.int64).reshape(-1)
        values = np.ascontiguousarray(values, dtype=float).reshape(-1)
        if idx.size != values.size:
            raise ParameterError(f"{idx.size} dof and {values.size} values: need one value per dof")
        w = self._w
        background = (not wait and w.factor_method == "qdldl" and idx.size <= i1 - i0)
        if not background:
            self.close()
        elif self._bg is None:
            self._bg = _BackgroundStep(w, self._f_couple, self._u, self._v, self._a, i0,
                                       *self._loop)
        loc = self._bg.f_idx if background else np.empty(idx.size, np.int64)
        if not window_dof_core(idx, i0, i1, loc):
            raise ParameterError(f"load outside the active window ({i0}, {i1}): move the window first")
        if not background:
            w.step_split(self._f_couple, loc, values)
            self._write_back()
            return
        self._bg.f_val[:idx.size] = values
        self.post_loaded(idx.size)

    def load_buffers(self):
        """``(f_idx, f_val)``: the background step's load buffers (room for one entry per
        window dof), or None before the first background step (:meth:`step_sparse` with
        ``wait=False`` starts it). A caller that writes a step's ``m`` loads there itself, the
        dof in the window's numbering (:func:`window_dof_core`) and their values [N, N m],
        after :meth:`wait`, posts the step with :meth:`post_loaded`."""
        bg = self._bg
        return None if bg is None else (bg.f_idx, bg.f_val)

    def post_loaded(self, m: int) -> None:
        """Run the next step in the background with the ``m`` loads the caller wrote into
        :meth:`load_buffers` (what :meth:`step_sparse` does after writing them).

        Parameters
        ----------
        m : int, number of loads in the buffers
        """
        bg = self._bg
        w = self._w
        bg.worker.ctl[ARG] = m
        bg.worker.post()
        w.t += w.dt
        w.n_steps += 1
        self.t = w.t
        self.n_steps += 1

    def energy(self) -> tuple[float, float]:
        """``(kinetic, strain)`` energy of the whole structure [J]."""
        return 0.5 * float(self.v @ (self.M @ self.v)), 0.5 * float(self.u @ (self.K @ self.u))
