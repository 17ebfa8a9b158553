"""The coupler's evaluation of a Newton iterate as one compiled call.

:meth:`railexu.cosim.coupler.Coupler.evaluate` joins five parts: the wheelset states of the
vehicle's coordinates, the wheel kinematics on the centreline, the rail sections at the
wheels, the contact of all wheels and the wheelset loads. Each part is a compiled kernel of
its own layer. Called one by one from Python, the calls and the arrays between them cost
about as much as the contact itself (about 70 us of an evaluation of 8 wheels, measured on
the paper's C1 case). :func:`iterate_core` calls the same kernels in the same order in one
compiled call:

1. :func:`railexu.vehicle.adapter.wheelset_states_core`: poses and twists of the wheelsets
   from the coordinates ``q`` and velocities ``q_t`` (``NodeRigidBodyRotVecLG`` nodes);
2. :func:`railexu.cosim.kinematics.kinematics_core`: arc lengths, lateral offsets, angles of
   attack, the wheels' arc lengths;
3. :func:`railexu.track.model.rail_sections_core`: the rail sections at the wheels in the
   flexible track's state the rails show (:meth:`railexu.cosim.flexible.FlexibleRails.section_state`);
4. :func:`wheel_states_core`: the wheelset states per wheel, written straight into the
   inputs of the shared contact evaluation;
5. :func:`railexu.cosim.shared.post_evaluation_core`: the contact of all wheels, shared with
   the track's background thread when it serves the evaluation
   (:class:`~railexu.cosim.shared.SharedWheelContact`; alone, the vehicle's thread evaluates
   every wheel);
6. :func:`iterate_finish_core`: the per-wheel sums and the Newton relaxation
   (:func:`relaxed_update_core`, also the last part of the evaluation one part at a time);
7. with a vehicle that offers them (``load_args``: the Exudyn adapter with the contact
   Jacobian), :func:`iterate_loads_core`: the wheelset sums (:func:`wheelset_loads_core`) and
   the applied loads with the contact Jacobian's cancellation
   (:func:`railexu.vehicle.adapter.applied_loads_core`); the vehicle then only writes them
   into Exudyn (``write_applied``).

The results are bit-identical to the parts called one by one (the same kernels on the same
inputs). :class:`FusedEvaluation` is used when the parts offer their compiled form: a vehicle
adapter with ``state_args`` (:class:`railexu.vehicle.adapter.ExudynVehicleAdapter`), rails
with ``section_tables`` and ``section_state`` (:class:`railexu.cosim.flexible.FlexibleRails`)
and a contact with the shared evaluation's job (:class:`~railexu.cosim.shared.SharedWheelContact`).
Other parts (rigid or irregular rails, a test vehicle, wheel defects) are evaluated one part
at a time.
"""
from __future__ import annotations

import numba
import numpy as np

from .._packed import pack_args
from ..contact import forces as cf
from ..track.model import rail_sections_core
from ..vehicle.adapter import applied_loads_core, wheelset_states_core
from .kinematics import kinematics_core
from .shared import SharedWheelContact, post_evaluation_core

__all__ = ["FusedEvaluation", "iterate_core", "iterate_finish_core", "iterate_loads_core",
           "wheel_states_core", "wheelset_loads_core", "relaxed_update_core"]


@numba.njit(cache=True)
def wheel_states_core(wheel_ws, ws_pos, ws_rot, ws_vel, ws_omega, pos, rot, vel, omega):
    """The wheelset states of each wheel's wheelset (numba gather).

    Parameters
    ----------
    wheel_ws : ndarray (n_wheels,) int64, wheelset of each wheel
    ws_pos, ws_vel, ws_omega : ndarray (n_wheelsets, 3), centre [m], velocity [m/s], angular
        velocity [rad/s]
    ws_rot : ndarray (n_wheelsets, 3, 3), rotation matrices
    pos, rot, vel, omega : outputs, the same per wheel
    """
    for k in range(wheel_ws.shape[0]):
        i = wheel_ws[k]
        for a in range(3):
            pos[k, a] = ws_pos[i, a]
            vel[k, a] = ws_vel[i, a]
            omega[k, a] = ws_omega[i, a]
            for b in range(3):
                rot[k, a, b] = ws_rot[i, a, b]


@numba.njit(cache=True)
def relaxed_update_core(new, new_qyx, new_active, relax, out, qyx, n_active):
    """The coupler's loads of an evaluation: the new contact result, blended with the previous
    one on relaxed Newton iterates, ``F = F_prev + relax (F_new - F_prev)``
    (:class:`~railexu.cosim.coupler.NewtonRelaxation`).

    Parameters
    ----------
    new : ndarray (n_wheels, 12), the contact's loads per wheel: force [N] and moment [N m] on
        the wheelset centre and on the rail section
    new_qyx : ndarray (n_wheels, 3), the contact's per-wheel ``(Q, Y, X)`` [N]
    new_active : ndarray (n_wheels,) int64, its loaded points per wheel
    relax : float, relaxation factor in (0, 1] [-] (1: the new result as it is)
    out, qyx, n_active : the coupler's arrays of the same shapes (updated in place)
    """
    if relax < 1.0:
        for w in range(out.shape[0]):
            for a in range(out.shape[1]):
                out[w, a] = out[w, a] + relax * (new[w, a] - out[w, a])
            for a in range(3):
                qyx[w, a] = qyx[w, a] + relax * (new_qyx[w, a] - qyx[w, a])
    else:
        # loops, not slice assignments: those compile numba's broadcasting checks, 1-2 s each
        for w in range(out.shape[0]):
            for a in range(out.shape[1]):
                out[w, a] = new[w, a]
            for a in range(3):
                qyx[w, a] = new_qyx[w, a]
    for w in range(n_active.shape[0]):
        n_active[w] = new_active[w]


@numba.njit(cache=True)
def wheelset_loads_core(out_wheel, F):
    """Per wheelset the sum of its two wheels' rows, ``F[i] = out[2 i] + out[2 i + 1]``.

    Parameters
    ----------
    out_wheel : ndarray (2 n_wheelsets, 12), per wheel the force [N] and moment [N m] on the
        wheelset centre and on the rail section (wheel ``2 i + side`` on wheelset ``i``)
    F : ndarray (n_wheelsets, 12), output
    """
    for i in range(F.shape[0]):
        for a in range(F.shape[1]):
            F[i, a] = out_wheel[2 * i, a] + out_wheel[2 * i + 1, a]


@numba.njit(cache=True, nogil=True)
def iterate_loads_core(out_wheel, F, drive, states, loads):  # pragma: no cover - compiled
    """The vehicle's applied loads of an evaluation: the wheelset sums
    (:func:`wheelset_loads_core`), kept for the next step's start, and the applied loads
    with the contact Jacobian's cancellation at the wheelset states
    (:func:`railexu.vehicle.adapter.applied_loads_core`).

    Parameters
    ----------
    out_wheel : ndarray (n_wheels, 12), the coupler's per-wheel loads [N, N m]
    F : ndarray (n_wheelsets, 12), output: the wheelset sums
    drive : ndarray (3,), global drive force on the leading car body [N]
    states : tuple, the wheelset states of :func:`iterate_core`
    loads : tuple ``(base, gen, torque, A, K, D, off, corr, keep)``, the vehicle adapter's
        ``load_args``: the outputs ``gen``, ``torque``, ``corr`` of ``applied_loads_core``
        and ``keep`` (n_wheelsets, 6), the wheelset loads' first six columns
    """
    _idx, _ref, ws_pos, ws_rot, ws_vel, ws_omega = states
    base, gen, torque, A, K, D, off, corr, keep = loads
    wheelset_loads_core(out_wheel, F)
    for i in range(keep.shape[0]):
        for a in range(6):
            keep[i, a] = F[i, a]
    applied_loads_core(base, F, drive, gen, torque, A, K, D, off, ws_pos, ws_rot, ws_vel,
                       ws_omega, corr)


@numba.njit(cache=True, nogil=True)
def iterate_finish_core(job, relax, result):  # pragma: no cover - compiled
    """The end of an evaluation: the per-wheel sums and the coupler's relaxed loads.

    Parameters
    ----------
    job : tuple, the arguments of :func:`railexu.contact.forces.evaluate_wheels_core`
        (the contact's outputs ``out_reg`` and ``out_wheel`` are its last two)
    relax : float, ``< 1`` blends the new contact result with the previous one,
        ``F = F_prev + relax (F_new - F_prev)`` [-]
    result : tuple of five arrays: the contact's per-wheel sums ``c_qyx`` (n, 3) [N] and
        loaded points ``c_n_active`` (n,) (outputs), and the coupler's ``out_wheel`` (n, 12),
        ``qyx`` (n, 3) and ``n_active`` (n,) of :func:`relaxed_update_core`
    """
    (_pi, _ss, _e0, _r0, _ch, _ns, _FK, _nFK, _FC, _TK, _nTK, _TC, _RK, _nRK, _RC, _RS, _nRS,
     _wp, _wr, _wv, _ww, _rp, _rf, _rv, _rw, _st, _par, _kt, _mr, _ctl, _scan, _det, _recs,
     out_reg, new) = job
    c_qyx, c_nact, out, qyx, n_active = result
    cf.wheel_summary_core(out_reg, c_qyx, c_nact)
    relaxed_update_core(new, c_qyx, c_nact, relax, out, qyx, n_active)


@numba.njit(cache=True, nogil=True)
def iterate_core(q, qt, u, v, packed, mode, relax, max_spin, with_loads,
                 drive):  # pragma: no cover - compiled
    """One evaluation of the contact of all wheels at the vehicle state ``(q, qt)`` (module
    docstring).

    Parameters
    ----------
    q, qt : ndarray (n,), the vehicle's ODE2 coordinates and velocities
    u, v : ndarray (n_free,), the rail state the rails show [m, rad], [m/s, rad/s]
    packed : railexu._packed.Packed, the arguments that stay the same arrays over the run,
        ``(states, centre, kin, tables, sides, wheel_ws, cctl, job, result, F, loads)``
        (:func:`railexu._packed.pack_args`; unboxing them one by one at every call cost
        about 15 us):

    states : tuple ``(idx, ref, ws_pos, ws_rot, ws_vel, ws_omega)`` of
        :func:`railexu.vehicle.adapter.wheelset_states_core` (the last four outputs)
    centre : tuple, the design centreline (``CentrelineData``)
    kin : tuple ``(e0, s_ws, s_wheel, y_ws, aoa, wheel_pos)`` of
        :func:`railexu.cosim.kinematics.kinematics_core` (``s_ws`` in and out, the rest out)
    tables : tuple, the rail interpolation tables (``TrackModel.section_tables``)
    sides : ndarray (n_wheels,) int64, the rail of each wheel (0 left, 1 right)
    wheel_ws : ndarray (n_wheels,) int64, the wheelset of each wheel
    cctl : ndarray int64, the control array of the shared evaluation
    job : tuple, the arguments of :func:`railexu.contact.forces.evaluate_wheels_core`; its
        kinematic inputs receive the wheel states and the rail sections
    result : tuple, the outputs of :func:`iterate_finish_core`
    F, loads : the arguments of :func:`iterate_loads_core`

    mode : float, the contact's scan mode (``ctl[0]``, :func:`railexu.contact.forces.scan_mode`)
    relax : float, the Newton relaxation factor (:func:`iterate_finish_core`) [-]
    max_spin : int, polls for the other thread's wheels before giving up
    with_loads : bool, also compute the vehicle's applied loads (:func:`iterate_loads_core`
        of ``result[2], F, drive, states, loads``) once the evaluation is complete
    drive : ndarray (3,), global drive force on the leading car body [N] (of
        :func:`iterate_loads_core`)

    Returns
    -------
    int, as :func:`railexu.cosim.shared.post_evaluation_core`: ``n >= 0`` the wheels the
    vehicle's thread evaluated (the evaluation is complete); ``-(n + 1)``: the other thread's
    wheels were not finished in time and neither :func:`iterate_finish_core` nor
    :func:`iterate_loads_core` was called
    """
    states, centre, kin, tables, sides, wheel_ws, cctl, job, result, F, loads = packed.args
    idx, ref, ws_pos, ws_rot, ws_vel, ws_omega = states
    wheelset_states_core(q, qt, idx, ref, ws_pos, ws_rot, ws_vel, ws_omega)
    stations, curvature, grade, cant, heading, cant_base, grid, position, tangent = centre
    e0, s_ws, s_wheel, y_ws, aoa, wheel_pos = kin
    kinematics_core(stations, curvature, grade, cant, heading, cant_base, grid, position,
                    tangent, ws_pos, ws_rot, s_ws, e0, s_wheel, y_ws, aoa, wheel_pos)
    (pair_idx, side_sign, e0w, r0w, crown_height, n_scan, FK, nFK, FC, TK, nTK, TC, RK, nRK,
     RC, RS, nRS, j_ws_pos, j_ws_rot, j_ws_vel, j_ws_omega, j_rail_pos, j_rail_frame,
     j_rail_vel, j_rail_omega, state, par, ktab, min_ratio, ctl, scan, det, recs, out_reg,
     out_wheel) = job
    tab, dofs, side_s0, side_off, side_cnt = tables
    rail_sections_core(tab, dofs, side_s0, side_off, side_cnt, sides, s_wheel, u, v,
                       j_rail_pos, j_rail_frame, j_rail_vel, j_rail_omega)
    wheel_states_core(wheel_ws, ws_pos, ws_rot, ws_vel, ws_omega, j_ws_pos, j_ws_rot,
                      j_ws_vel, j_ws_omega)
    ctl[0] = mode
    n = post_evaluation_core(cctl, job, max_spin)
    if n >= 0:
        iterate_finish_core(job, relax, result)
        if with_loads:
            iterate_loads_core(result[2], F, drive, states, loads)
    return n


class FusedEvaluation:
    """The coupler's evaluation of an iterate in one compiled call (module docstring).

    Build it with :meth:`of`, which returns None when a part has no compiled form.

    Parameters
    ----------
    coupler : railexu.cosim.coupler.Coupler
    vehicle : the vehicle adapter (``state_args``)
    """

    def __init__(self, coupler, vehicle):
        self.vehicle = vehicle
        self.rails = coupler.rails
        self.contact = c = coupler.contact
        k = coupler.kin
        states = tuple(vehicle.state_args)
        self._result = (c.qyx, c.n_active, coupler.out_wheel, coupler.qyx, coupler.n_active)
        adaptive = c.adaptive_scan
        self._mode = {True: cf.scan_mode("auto" if adaptive else True),
                      False: cf.scan_mode(False)}
        #: the per-wheel inputs of the last evaluation: wheelset states (4 arrays), rail
        #: sections (4 arrays)
        self.inputs = c.inputs
        loads = getattr(vehicle, "load_args", None)
        #: True when the call also computes the vehicle's applied loads (a vehicle adapter
        #: with ``load_args`` and ``write_applied``)
        self.has_loads = loads is not None and hasattr(vehicle, "write_applied")
        n = len(states[0])
        # without the vehicle's loads, arrays of the same types (one compiled version)
        loads = tuple(loads) if self.has_loads else (
            np.zeros(6), np.zeros(6), np.zeros((n, 3)), np.zeros((n, 3, 3)),
            np.zeros((n, 6, 6)), np.zeros((n, 6, 6)), np.zeros((n, 3)), np.zeros((n, 6)),
            np.zeros((n, 6)))
        self._no_drive = np.zeros(3)
        #: the call's fixed arguments, unboxed once (:mod:`railexu._packed`): the arrays are
        #: the parts' own, never rebound over the run (the coupler's ``F`` receives the
        #: wheelset sums)
        self._packed = pack_args((
            states, tuple(coupler.centre), (k.e0, k.s_ws, k.s_wheel, k.y_ws, k.aoa, k.wheel_pos),
            tuple(self.rails.section_tables),
            np.ascontiguousarray(coupler.layout.wheel_side, np.int64),
            np.ascontiguousarray(coupler.layout.wheel_ws, np.int64), c.cctl, c.job,
            self._result, coupler._F_ws, loads))

    @classmethod
    def of(cls, coupler, vehicle) -> "FusedEvaluation | None":
        """The fused evaluation of ``coupler`` with ``vehicle``, or None if the vehicle, the
        rails or the contact has no compiled form (module docstring; rails that wrap others,
        :class:`railexu.cosim.irregular.IrregularRails`, have none)."""
        # the rails' class must define the section state: a wrapper that forwards attributes
        # to the rails it wraps (irregular rails) changes the sections and has no compiled form
        if (getattr(vehicle, "state_args", None) is None
                or not hasattr(type(coupler.rails), "section_state")
                or not isinstance(coupler.contact, SharedWheelContact)):
            return None
        return cls(coupler, vehicle)

    def __call__(self, q, qt, full: bool, relax: float, drive=None,
                 with_loads: bool = False) -> bool:
        """Evaluate the contact at ``(q, qt)``; ``full`` scans the wheel profiles
        (:meth:`railexu.cosim.coupler.Coupler.evaluate`), ``relax`` is the relaxation factor
        [-]. With ``with_loads`` (and :attr:`has_loads`), also the vehicle's applied loads
        (:func:`iterate_loads_core`: the wheelset sums into the coupler's array
        ``_F_ws`` (n_wheelsets, 12) [N, N m]; the drive force ``drive`` (3,) or None [N]) in
        the vehicle's ``load_args``.

        Returns
        -------
        bool, True when the loads were computed (the vehicle writes them with
        ``write_applied``); False without them, or when the other thread's wheels came late
        (the caller computes the loads then)
        """
        u, v = self.rails.section_state()
        c = self.contact
        with_loads = bool(with_loads and self.has_loads)
        n = iterate_core(np.asarray(q, float), np.asarray(qt, float), u, v, self._packed,
                         self._mode[bool(full)], float(relax), c.max_spin, with_loads,
                         self._no_drive if drive is None else drive)
        c.finish(n)
        if n < 0:
            iterate_finish_core(c.job, float(relax), self._result)
            return False
        return with_loads
