"""The wheels' contact shared between the vehicle's thread and the track's background thread.

With the flexible track's step in a background thread (``run.track_step = "background"``,
:mod:`railexu.fem.background`), that thread is idle for most of a time step: it finishes a
track step and computes the next one's history while the vehicle starts its step, and then
waits for the next accepted step. The contact evaluations of the vehicle's Newton iterates
fall in that time. :class:`SharedWheelContact` lets the background thread evaluate a part
of the wheels of each evaluation:

* the vehicle's thread copies the evaluation's inputs into arrays both threads see, opens
  the evaluation's *tickets* (one per wheel) and posts it;
* both threads claim tickets, one wheel at a time, by advancing a shared counter with an
  atomic compare-and-exchange (:func:`~railexu.fem.background.compare_exchange`), and
  evaluate the wheel they claimed (:func:`~railexu.contact.forces.evaluate_wheel_of_core`,
  which reads and writes only that wheel's rows);
* each finished wheel is counted with an atomic addition; the vehicle's thread returns
  once all wheels of the evaluation are counted.

The tickets grow monotonically over the run (evaluation ``j`` owns the tickets
``[j n, (j + 1) n)`` of ``n`` wheels), so a thread that comes late to an evaluation finds its
tickets taken and claims nothing; no ticket is claimed twice. When the background thread is
busy with the track (the first evaluation of a step often meets it computing the next
step's history) or not running, the vehicle's thread evaluates every wheel itself: sharing
never waits for the other thread to start. Every wheel is evaluated by the same compiled
code from the same inputs, whichever thread takes it, so the results are bit-identical to
the evaluation in one thread.

The worker loop :func:`shared_worker_loop` serves the track's steps and, between them, the
posted evaluations; it computes the track's next history in pieces and serves a posted
evaluation between two pieces.

Control array ``cctl`` (``int64``, :data:`CCTL_SIZE` entries): ``[C_POSTED]`` the last
evaluation posted, ``[C_END]`` one past its last ticket, ``[C_NEXT]`` the next unclaimed
ticket, ``[C_FIN]`` the tickets finished.
"""
from __future__ import annotations

import numba
import numpy as np

from ..fem.background import (DONE, POSTED, compare_exchange, fetch_add, idle_or_exit,
                              load_acquire, store_release, wait_at_least)
from ..fem.window import HISTORY_CHUNKS, serve_track_step, track_history_part
from ..contact.forces import evaluate_wheel_of_core
from ..vehicle.contact_adapter import RailexuWheelContact

__all__ = ["SharedWheelContact", "shared_worker_loop", "claim_wheels_core",
           "shared_evaluate_core", "post_evaluation_core", "wait_finished_core", "CCTL_SIZE",
           "C_POSTED", "C_END", "C_NEXT", "C_FIN"]

#: indices into the control array of a shared evaluation
C_POSTED, C_END, C_NEXT, C_FIN = 0, 1, 2, 3
#: entries of the control array
CCTL_SIZE = 4
#: polls of the vehicle's thread for the other thread's wheels before it checks that the
#: background thread is alive (about 0.5 s)
_SPIN = 20_000_000


@numba.njit(cache=True)
def claim_wheels_core(cctl, job):  # pragma: no cover - compiled
    """Claim and evaluate wheels of the posted evaluation until its tickets are taken.

    Parameters
    ----------
    cctl : ndarray (CCTL_SIZE,) int64, the control array (module docstring)
    job : tuple, the arguments of :func:`railexu.contact.forces.evaluate_wheels_core`

    Returns
    -------
    int, wheels evaluated by this call
    """
    nw = job[0].shape[0]
    end = load_acquire(cctl, C_END)
    start = end - nw
    n = 0
    while True:
        t = load_acquire(cctl, C_NEXT)
        if t >= end:
            return n
        if compare_exchange(cctl, C_NEXT, t, t + 1):
            evaluate_wheel_of_core(t - start, *job)
            fetch_add(cctl, C_FIN, 1)
            n += 1


@numba.njit(cache=True, nogil=True)
def shared_evaluate_core(cctl, ws_pos, ws_rot, ws_vel, ws_omega, rail_pos, rail_frame,
                         rail_vel, rail_omega, job, max_spin):  # pragma: no cover - compiled
    """The vehicle's side of a shared evaluation: copy the inputs into the job's arrays, post
    the evaluation, claim wheels (:func:`claim_wheels_core`), wait for the other thread's.

    Parameters
    ----------
    cctl : ndarray (CCTL_SIZE,) int64, the control array
    ws_pos, ws_rot, ws_vel, ws_omega, rail_pos, rail_frame, rail_vel, rail_omega : the
        kinematic inputs of :func:`railexu.contact.forces.evaluate_wheels_core`, one row per
        wheel (SI units as there)
    job : tuple, the arguments of :func:`~railexu.contact.forces.evaluate_wheels_core`, whose
        kinematic inputs are the arrays both threads read
    max_spin : int, polls for the other thread's wheels before giving up

    Returns
    -------
    int, ``n`` the wheels evaluated by the vehicle's thread; ``-(n + 1)`` if the other
    thread's wheels were not finished after ``max_spin`` polls (call
    :func:`wait_finished_core` to go on waiting)
    """
    (pair_idx, side_sign, e0, r0, crown_height, n_scan, FK, nFK, FC, TK, nTK, TC, RK, nRK, RC,
     RS, nRS, j_ws_pos, j_ws_rot, j_ws_vel, j_ws_omega, j_rail_pos, j_rail_frame, j_rail_vel,
     j_rail_omega, state, par, ktab, min_ratio, ctl, scan, det, recs, out_reg, out_wheel) = job
    # loops, not slice assignments: those compile numba's broadcasting checks, 1-2 s each
    for w in range(ws_pos.shape[0]):
        for a in range(3):
            j_ws_pos[w, a] = ws_pos[w, a]
            j_ws_vel[w, a] = ws_vel[w, a]
            j_ws_omega[w, a] = ws_omega[w, a]
            j_rail_pos[w, a] = rail_pos[w, a]
            j_rail_vel[w, a] = rail_vel[w, a]
            j_rail_omega[w, a] = rail_omega[w, a]
            for b in range(3):
                j_ws_rot[w, a, b] = ws_rot[w, a, b]
                j_rail_frame[w, a, b] = rail_frame[w, a, b]
    return post_evaluation_core(cctl, job, max_spin)


@numba.njit(cache=True, nogil=True)
def post_evaluation_core(cctl, job, max_spin):  # pragma: no cover - compiled
    """:func:`shared_evaluate_core` of the inputs already in the job's arrays: post the
    evaluation, claim wheels, wait for the other thread's (the same returns)."""
    end = cctl[C_END] + job[0].shape[0]
    store_release(cctl, C_END, end)          # the job's inputs are visible with it
    store_release(cctl, C_POSTED, cctl[C_POSTED] + 1)
    n = claim_wheels_core(cctl, job)
    if not wait_finished_core(cctl, max_spin):
        return -(n + 1)
    return n


@numba.njit(cache=True, nogil=True)
def wait_finished_core(cctl, max_spin):  # pragma: no cover - compiled
    """True once every ticket of the posted evaluation is finished (False after ``max_spin``
    polls)."""
    return wait_at_least(cctl, C_FIN, cctl[C_END], max_spin)


@numba.njit(cache=True, nogil=True)
def shared_worker_loop(ctl, max_idle, track, cctl, job):  # pragma: no cover - compiled
    """The background thread's loop: the track's steps and, between them, the wheels of
    posted contact evaluations (:func:`claim_wheels_core`). The loop of
    :meth:`railexu.fem.WindowedNewmark.share_worker`.

    After a track step (:func:`railexu.fem.window.serve_track_step`) the next step's history
    is computed in :data:`railexu.fem.window.HISTORY_CHUNKS` pieces of each of its two passes
    (:func:`railexu.fem.window.track_history_part`, a few us each), and a posted contact
    evaluation is served between two pieces: the history is not needed before the next
    accepted step, the contact is needed now.
    """
    done = load_acquire(ctl, DONE)
    # the next part of the history of st[done % 2] (-1: done); an int64, not the literal 0,
    # which numba's type inference would compile the callees for once more
    part = np.int64(0)
    seen = load_acquire(cctl, C_POSTED)
    idle = 0
    while True:
        d, part = serve_track_step(ctl, track, done, part)
        if d != done:
            done = d
            idle = 0
            continue
        s = load_acquire(cctl, C_POSTED)
        if s != seen:
            seen = s
            claim_wheels_core(cctl, job)
            idle = 0
            continue
        if part >= 0:
            part = track_history_part(track, done % 2, part, HISTORY_CHUNKS)
            idle = 0
            continue
        idle += 1
        r = idle_or_exit(ctl, idle, max_idle)
        if r >= 0:
            return r


class SharedWheelContact(RailexuWheelContact):
    """:class:`~railexu.vehicle.contact_adapter.RailexuWheelContact` whose evaluations the
    background thread of the flexible track shares (module docstring).

    Parameters
    ----------
    contact : railexu.contact.forces.WheelRailContact, with one pair per wheel in wheel order
    e0 : float, tape-circle half distance [m]
    r0 : float, nominal rolling radius [m]
    adaptive_scan : bool, the adaptive rescan at the first iterate of a step
    worker_alive : callable or None, ``() -> bool``, whether the background thread runs (it is
        asked only when the other thread's wheels take longer than about half a second)

    Attributes
    ----------
    n_wheels_here : int, wheels evaluated by the vehicle's thread so far
    n_wheels_total : int, wheels evaluated so far (both threads)
    """

    #: polls for the other thread's wheels before the alive check (about 0.5 s)
    max_spin = _SPIN

    def __init__(self, contact, e0: float, r0: float, adaptive_scan: bool = True,
                 worker_alive=None):
        super().__init__(contact, e0, r0, adaptive_scan)
        nw = contact.n_wheels
        self.cctl = np.zeros(CCTL_SIZE, np.int64)
        inputs = (np.zeros((nw, 3)), np.zeros((nw, 3, 3)), np.zeros((nw, 3)), np.zeros((nw, 3)),
                  np.zeros((nw, 3)), np.zeros((nw, 3, 3)), np.zeros((nw, 3)), np.zeros((nw, 3)))
        self.job = (*self._static, *inputs, *self._tail)
        self.worker_alive = worker_alive
        self.n_wheels_here = 0
        self.n_wheels_total = 0

    @classmethod
    def sharing(cls, contact: RailexuWheelContact, rails) -> "SharedWheelContact":
        """The shared version of ``contact``, its evaluations handed to the background thread
        of the flexible rails ``rails`` (:meth:`railexu.cosim.flexible.FlexibleRails.share_worker`).

        Parameters
        ----------
        contact : RailexuWheelContact
        rails : FlexibleRails
        """
        shared = cls(contact.c, contact.e0, contact.r0, contact.adaptive_scan,
                     worker_alive=lambda: rails.worker_alive)
        rails.share_worker(shared_worker_loop, (shared.cctl, shared.job))
        return shared

    @classmethod
    def alone(cls, contact: RailexuWheelContact) -> "SharedWheelContact":
        """The shared version of ``contact`` that no other thread serves: the vehicle's thread
        evaluates every wheel (the inputs of the coupler's compiled evaluation,
        :mod:`railexu.cosim.fused`, without the sharing)."""
        return cls(contact.c, contact.e0, contact.r0, contact.adaptive_scan)

    @property
    def inputs(self) -> tuple:
        """The job's kinematic input arrays ``(ws_pos, ws_rot, ws_vel, ws_omega, rail_pos,
        rail_frame, rail_vel, rail_omega)``, one row per wheel, which both threads read."""
        k = len(self._static)
        return self.job[k:k + 8]

    def _run(self, ws_pos, ws_rot, ws_vel, ws_omega, rail_pos, rail_frame, rail_vel,
             rail_omega) -> None:
        self.finish(shared_evaluate_core(self.cctl, ws_pos, ws_rot, ws_vel, ws_omega, rail_pos,
                                         rail_frame, rail_vel, rail_omega, self.job,
                                         self.max_spin))

    def finish(self, n: int) -> None:
        """Complete an evaluation posted by :func:`post_evaluation_core` (or
        :func:`shared_evaluate_core`), which returned ``n``: wait for the other thread's
        wheels if it timed out, and count the wheels.

        Raises
        ------
        RuntimeError
            if the background thread ended while it held wheels of the evaluation.
        """
        if n < 0:
            n = -n - 1
            while not wait_finished_core(self.cctl, self.max_spin):
                alive = self.worker_alive
                if alive is not None and not alive():
                    raise RuntimeError("the background thread ended during a shared contact "
                                       "evaluation: its wheels were not evaluated")
        self.n_wheels_here += n
        self.n_wheels_total += self.c.n_wheels
