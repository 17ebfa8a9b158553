"""The coupler: the forward-stepping co-simulation step of a vehicle on its rails.

Scheme
------
One step ``t_n -> t_{n+1} = t_n + dt`` of the reference paper's forward-stepping scheme (see
:mod:`railexu.cosim.flexible` for the track side):

(a) **Every Newton iterate of the vehicle** (:meth:`Coupler.on_iterate`): the wheelset poses
    of the iterate (from the vehicle adapter) -> the wheel kinematics on the centreline
    (:class:`~railexu.cosim.kinematics.WheelKinematics`) -> the rail sections at the wheels in
    the state of the *last completed track step* (``rails.sections``; flexible rails may show
    it extrapolated to the end of the step, ``run.rail_predictor``) -> the contact of all
    wheels in one call (``contact.evaluate``) -> the loads back to the vehicle
    (:meth:`Coupler.write_loads`, the one place where the loads of an iterate are written),
    with the drive (:class:`~railexu.cosim.drive.SpeedDrive`, sampled at the step's first
    evaluated iterate and held on the later ones). Late iterates are relaxed
    (:class:`NewtonRelaxation`). A later iterate of the step whose wheels hardly moved since
    the step's last evaluation reuses that evaluation (:class:`IterateReuse`): on a vehicle
    whose Newton Jacobian carries the contact's stiffness and damping, the wheelsets then feel
    the contact's linearisation about the evaluated iterate. The contact's stiffness and
    damping, measured by finite differences of this evaluation
    (:meth:`Coupler.contact_jacobian`, every ``jacobian_every`` metres), go to the vehicle's
    Newton Jacobian
    (``vehicle.set_contact_jacobian``; :class:`railexu.vehicle.jacobian.ContactJacobian`,
    whose connector forces the adapter cancels, so the converged state is unchanged).
(b) **Acceptance of the step** (:meth:`Coupler.on_accept`): the contact state is committed;
    the loads go to the track, ``rails.advance(t, loads)``, with the clock checked (``t``
    must be the previous time plus ``dt``); then every recorder and monitor is fed one
    :class:`~railexu.cosim.interfaces.StepRecord` (channels, instability monitor, progress,
    result flushes, visualisation frames).

The vehicle is reached only through a duck-typed adapter (``railexu.vehicle.adapter``) with
``wheelset_states(q, qt)``, ``carbody_translation(q, qt)``, ``write_loads(F, drive)``,
``spin(qt)`` (``F`` is the coupler's working array, overwritten by the next write: copy it to
keep it) and, for the recorders, ``carbody_states()``, ``bogie_points()``,
``constraint_error(ws_pos, ws_rot)``, ``coupler_forces()``; a test can drive the coupler with
a vehicle of its own (no Exudyn needed).
"""
from __future__ import annotations

from dataclasses import dataclass

import numba
import numpy as np

from .._validate import ParameterError, check_positive, check_range
from ..case import REUSE_DV, REUSE_DV_MAX, REUSE_DX, REUSE_DX_MAX
from ..contact.forces import normal_stiffness
from .fused import (FusedEvaluation, relaxed_update_core, wheel_states_core,
                    wheelset_loads_core)
from .interfaces import RailLoads, RailState, StepRecord, WheelLayout
from .kinematics import WheelKinematics
from .monitor import InstabilityLimits, InstabilityMonitor, all_finite_core

__all__ = ["Coupler", "NewtonRelaxation", "IterateReuse", "ClockError",
           "nominal_point_motion_core", "checked_stiffness"]


#: relative difference (Frobenius norms) of a measured contact stiffness from the closed-form
#: normal stiffness above which :func:`checked_stiffness` takes the closed form
STIFFNESS_SPREAD = 0.5


def checked_stiffness(measured: np.ndarray, normal: np.ndarray,
                      spread: float = STIFFNESS_SPREAD) -> np.ndarray:
    """Per wheelset, the measured contact stiffness where it agrees with the closed-form normal
    stiffness, else the closed form.

    ``|measured - normal| <= spread |normal|`` (Frobenius norms) keeps the measured matrix: it
    holds what the closed form leaves out, the change of the contact geometry (the
    gravitational stiffness, about 1 % of the normal stiffness on the tread; measured 5-40 %
    off the closed form in flange contact). A jump of the contact force within the
    difference's step (a contact point that appears, vanishes or merges with another) gives a
    measured matrix far off the normal stiffness (over 100 times on the paper's curve); it is
    replaced by the closed form.

    Parameters
    ----------
    measured : ndarray (n, 3, 3), stiffness from finite differences [N/m]
    normal : ndarray (n, 3, 3), closed-form normal stiffness of the same contacts [N/m]
        (:func:`railexu.contact.forces.normal_stiffness`)
    spread : float, relative difference accepted [-]

    Returns
    -------
    ndarray (n, 3, 3) [N/m]
    """
    check_positive("spread", spread, "-")
    measured = np.asarray(measured, float)
    normal = np.asarray(normal, float)
    if measured.shape != normal.shape or measured.ndim != 3 or measured.shape[1:] != (3, 3):
        raise ParameterError(f"measured, normal have shapes {measured.shape}, {normal.shape}: "
                             f"need the same (n, 3, 3)")
    off = np.linalg.norm(measured - normal, axis=(1, 2))
    keep = off <= spread * np.linalg.norm(normal, axis=(1, 2))
    return np.where(keep[:, None, None], measured, normal)


@numba.njit(cache=True)
def nominal_point_motion_core(wheel_ws, wheel_sign, e0, r0, ws_pos, ws_rot, ws_vel, ws_omega,
                              pos, rot, vel, omega):
    """The largest motion of the wheels' nominal contact points between two wheelset states.

    The nominal contact point of a wheel is ``c = x + R (0, sign e0, -r0)`` (wheelset frame:
    ``x`` forward, ``y`` along the axle to the left, ``z`` up), its velocity
    ``v + omega x (c - x)``.

    Parameters
    ----------
    wheel_ws : ndarray (n_wheels,) int64, wheelset of each wheel
    wheel_sign : ndarray (n_wheels,) float, +1 left wheel, -1 right wheel
    e0 : float, half the distance between the tape circles [m]
    r0 : float, nominal rolling radius [m]
    ws_pos, ws_vel, ws_omega : ndarray (n_wheelsets, 3), the new state: centres [m], velocities
        [m/s], angular velocities [rad/s] (global)
    ws_rot : ndarray (n_wheelsets, 3, 3), the new rotation matrices
    pos, rot, vel, omega : ndarray (n_wheels, ...), the reference state per wheel (the working
        arrays of the last contact evaluation, :func:`wheel_states_core`)

    Returns
    -------
    (dx [m], dv [m/s]): the largest component of the change of a nominal contact point's
    position and of its velocity
    """
    dx = 0.0
    dv = 0.0
    an = np.empty(3)   # arms c - x of the new and the reference state
    ar = np.empty(3)
    for k in range(wheel_ws.shape[0]):
        i = wheel_ws[k]
        by = wheel_sign[k] * e0
        for a in range(3):
            an[a] = ws_rot[i, a, 1] * by - ws_rot[i, a, 2] * r0
            ar[a] = rot[k, a, 1] * by - rot[k, a, 2] * r0
        for a in range(3):
            b = (a + 1) % 3
            c = (a + 2) % 3
            d = abs((ws_pos[i, a] - pos[k, a]) + (an[a] - ar[a]))
            if d > dx:
                dx = d
            vn = ws_vel[i, a] + ws_omega[i, b] * an[c] - ws_omega[i, c] * an[b]
            vr = vel[k, a] + omega[k, b] * ar[c] - omega[k, c] * ar[b]
            d = abs(vn - vr)
            if d > dv:
                dv = d
    return dx, dv


@dataclass(frozen=True)
class IterateReuse:
    """When a later Newton iterate of a step reuses the step's last contact evaluation.

    A Newton iterate after the step's first evaluated one skips the contact evaluation while
    every wheel's nominal contact point (:func:`nominal_point_motion_core`) moved by at most
    ``dx`` and its velocity changed by at most ``dv`` since the step's last evaluation. The
    loads of that evaluation stay in place; on a vehicle whose Newton Jacobian carries the
    contact's stiffness and damping (``vehicle.contact_linearized``, the connectors of
    :class:`railexu.vehicle.jacobian.ContactJacobian`) the wheelsets then feel the contact's
    linearisation about the evaluated iterate, ``F + K dx + D dv``, and the iteration
    converges on it. The force error is that of the linearisation over the motion: for the
    contact Jacobian's ``K`` and ``D``, measured every metre, it is dominated by the
    hysteretic normal damping (its damping changes with the approach and its rate); measured
    on the paper's curve with the defaults, at most 12.2 N on wheelset loads up to 170 kN,
    below what the Newton tolerance 1e-4 itself leaves (up to 50 N against 1e-6). Vehicles
    without the contact's linearisation evaluate every iterate. The defaults skip the
    evaluation on about 0.7 iterates per step of the paper's case (2.85 -> 2.12 contact
    evaluations per step).

    Parameters
    ----------
    dx : float, largest motion of a nominal contact point since the last evaluation [m]
    dv : float, largest change of a nominal contact point's velocity [m/s]
    """

    dx: float = REUSE_DX
    dv: float = REUSE_DV

    def __post_init__(self):
        check_range("dx", self.dx, 0.0, REUSE_DX_MAX, "m", lo_open=True)
        check_range("dv", self.dv, 0.0, REUSE_DV_MAX, "m/s", lo_open=True)


class ClockError(RuntimeError):
    """The rails were asked to advance to a time that is not the previous one plus ``dt``."""


class NewtonRelaxation:
    """Relaxation of the contact loads over late Newton iterations.

    The contact law is not smooth everywhere: where the tread contact point jumps between
    two local minima of the gap (two-point contact, flange root), the force can flip between
    two values for changes of the coordinates far below the Newton tolerance and the
    iteration cycles. From iteration ``n_relax`` on, the new evaluation is therefore blended
    with the previous one, ``F = F_prev + relax (F_new - F_prev)``,
    ``relax = 0.5^(it - n_relax + 1)``, so the force freezes progressively at an average of
    the two states and Newton converges. Smooth steps converge before ``n_relax`` and are
    unaffected.

    Parameters
    ----------
    n_relax : int, first relaxed Newton iteration (0-based)

    Attributes
    ----------
    n_relaxed : int, relaxed evaluations so far
    """

    def __init__(self, n_relax: int = 5):
        self.n_relax = int(n_relax)
        self.n_relaxed = 0

    def factor(self, newton_it: int) -> float:
        """The relaxation factor of Newton iteration ``newton_it`` (1 = no relaxation)."""
        relax = 1.0 if newton_it < self.n_relax else 0.5 ** (newton_it - self.n_relax + 1)
        if relax < 1.0:
            self.n_relaxed += 1
        return relax


class Coupler:
    """The co-simulation step of a vehicle on its rails (see the module docstring).

    Parameters
    ----------
    rails : RailProvider, rigid or flexible rails (``sections``; ``advance`` if they move)
    contact : ContactEvaluator, batched contact of all wheels
    centreline : CentrelineData, the design centreline (``alignment.kernel_data``), for wheelset
        arc lengths, lateral offsets and yaw angles
    layout : WheelLayout, the wheels of the vehicle or train
    s_ws0 : array (n_wheelsets,), initial arc lengths of the wheelsets [m]
    dt : float or None, time step of vehicle and rails [s] (None: set later, before the first
        accepted step; the clock is checked against it)
    drive : SpeedDrive or None, the drive of the leading car body
    limits : InstabilityLimits or None, stop criteria (None: only non-finite coordinates)
    relaxation : NewtonRelaxation or None
    exact_post : bool, re-evaluate the contact on the converged coordinates at acceptance
        (one more evaluation per step); False uses the last Newton iterate's evaluation,
        which differs from the converged state by less than the Newton tolerance
    external_loads : callable or None, ``f(t) -> (n_wheelsets, 3)`` extra global forces on
        the wheelset centres [N] (tests: derailment by a lateral push)
    recorders : sequence of callables ``recorder(StepRecord)``, called after every accepted
        step, after the rails advanced and after the instability monitor
    reuse : IterateReuse or None, later Newton iterates of a step reuse the step's last
        evaluation while the wheels hardly moved (only on a vehicle with
        ``contact_linearized``; None: every iterate is evaluated)

    Attributes
    ----------
    n_eval : int, contact evaluations so far
    n_reused : int, Newton iterates that reused the step's last evaluation
    stop_reason : str or None, the monitor's reason to stop
    """

    def __init__(self, rails, contact, centreline, layout: WheelLayout, s_ws0, dt: float,
                 drive=None, limits: InstabilityLimits | None = InstabilityLimits(),
                 relaxation: NewtonRelaxation | None = None, exact_post: bool = False,
                 external_loads=None, recorders=(), reuse: IterateReuse | None = None):
        if dt is not None:
            check_positive("dt", dt, "s")
        self.rails = rails
        self.contact = contact
        self.centre = centreline
        self.layout = layout
        s_ws0 = np.asarray(s_ws0, float)
        if s_ws0.shape != (layout.n_wheelsets,):
            raise ParameterError(f"s_ws0 has shape {s_ws0.shape}: need ({layout.n_wheelsets},)")
        self.kin = WheelKinematics(centreline, contact.e0, s_ws0)
        self.dt = None if dt is None else float(dt)
        self.drive = drive
        self.relaxation = relaxation if relaxation is not None else NewtonRelaxation()
        self.exact_post = bool(exact_post)
        self.external_loads = external_loads
        self.monitor = InstabilityMonitor(limits, contact.r0, getattr(rails, "crown_height", 0.0),
                                          layout.n_wheels)
        self.recorders = list(recorders)
        self.reuse = reuse
        self.n_reused = 0
        self._side = layout.wheel_side
        self._sign = np.where(self._side == 0, 1.0, -1.0)
        self._r0 = float(np.max(np.atleast_1d(contact.r0)))
        self._ws = layout.wheel_ws
        n = layout.n_wheels
        # the wheelset states per wheel (working arrays of the contact evaluation)
        self._wheel_buf = (np.empty((n, 3)), np.empty((n, 3, 3)), np.empty((n, 3)),
                           np.empty((n, 3)))
        self.out_wheel = np.zeros((n, 12))
        self._F_ws = np.zeros((layout.n_wheelsets, 12))
        self.qyx = np.zeros((n, 3))
        self.n_active = np.zeros(n, np.int64)
        self.rail_state: RailState | None = None
        self.n_eval = 0
        self.n_steps = 0
        self._q_last = None
        self._fresh_step = True
        self._t_prev = 0.0
        self._accepted: RailLoads | None = None
        self._drive_load = None
        # the evaluation in one compiled call, built at the first evaluation (False: not yet)
        self._fused = False
        #: distance travelled between measurements of the contact's Jacobian [m] (None: only
        #: where :meth:`update_contact_jacobian` is called)
        self.jacobian_every: float | None = None
        self.n_jacobians = 0
        self._s_jacobian = float(s_ws0[0])

    # ------------------------------------------------------------------ properties
    @property
    def stop_reason(self) -> str | None:
        """The instability monitor's reason to stop, or None."""
        return self.monitor.stop_reason

    @property
    def keep_going(self) -> bool:
        """False once the monitor flagged an instability (the vehicle solver should stop)."""
        return self.monitor.stop_reason is None

    @property
    def s_ws(self) -> np.ndarray:
        """Arc lengths of the wheelsets of the last evaluation [m]."""
        return self.kin.s_ws

    # ------------------------------------------------------------------ (a) iterates
    def evaluate(self, vehicle, q, qt, t: float, write: bool = True, relax: float = 1.0,
                 full: bool = True, states=None) -> None:
        """Contact of all wheels at the vehicle state ``(q, qt)`` and (optionally) the loads
        written back.

        Parameters
        ----------
        vehicle : the vehicle adapter
        q, qt : the vehicle's coordinates and velocities (passed to the adapter)
        t : float, time [s]
        write : bool, write the loads to the vehicle
        relax : float, ``< 1`` blends the new contact result with the previous one
        full : bool, scan the whole wheel profiles (False: refine the last points)
        states : tuple or None, ``vehicle.wheelset_states(q, qt)`` if the caller read it
            already (None: read here)
        """
        fused = self._fused
        if fused is False or (fused is not None and fused.vehicle is not vehicle):
            fused = self._fuse(vehicle)
        loaded = False
        drive = None
        if fused is not None:
            # with the vehicle's applied loads in the same call where the vehicle offers them
            # (the drive is sampled first: it depends on the vehicle's state only)
            with_loads = write and fused.has_loads and self.external_loads is None
            drive = self._drive_sample(vehicle, q, qt, t) if with_loads else None
            loaded = fused(q, qt, full, relax, drive, with_loads)
        else:
            if states is None:
                states = vehicle.wheelset_states(q, qt)
            ws_pos, ws_rot, ws_vel, ws_omega = states
            self.kin.update(ws_pos, ws_rot)
            rp, rf, rv, rw = self.rails.sections(self._side, self.kin.s_wheel)
            self.rail_state = RailState(rp, rf, rv, rw)
            b = self._wheel_buf
            wheel_states_core(self._ws, ws_pos, ws_rot, ws_vel, ws_omega, *b)
            out_wheel, qyx, n_act = self.contact.evaluate(*b, rp, rf, rv, rw, full=full)
            relaxed_update_core(out_wheel, qyx, n_act, float(relax), self.out_wheel, self.qyx,
                                self.n_active)
        self.n_eval += 1
        if loaded:
            vehicle.write_applied(drive)
        elif write:
            self.write_loads(vehicle, q, qt, t, drive=drive)

    def _fuse(self, vehicle):
        """The evaluation in one compiled call with ``vehicle``
        (:class:`~railexu.cosim.fused.FusedEvaluation`), or None where a part has no compiled
        form; the per-wheel inputs and the rail state then live in the contact's arrays."""
        fused = FusedEvaluation.of(self, vehicle)
        self._fused = fused
        if fused is not None:
            self._wheel_buf = fused.inputs[:4]
            self.rail_state = RailState(*fused.inputs[4:])
        return fused

    def _drive_sample(self, vehicle, q, qt, t: float):
        """The drive force of this iterate [N] (ndarray (3,)), or None without a drive. The
        drive is a controller sampled once per step: at the step's first evaluated iterate,
        held on the later ones."""
        if self.drive is None or not self.drive.on:
            return None
        if self._fresh_step or self._drive_load is None:
            cb = getattr(vehicle, "carbody_args", None)
            if cb is not None:   # the leading car body's coordinates in q: one call
                self._drive_load = self.drive.force_at(q, qt, cb[0], cb[1], t)
            else:
                p, v = vehicle.carbody_translation(q, qt)
                self._drive_load = self.drive.force(p, v, t)
        return self._drive_load

    def write_loads(self, vehicle, q, qt, t: float, drive=None) -> None:
        """Write the loads of the last evaluation to the vehicle: per wheelset the sum of its
        two wheels' force and moment (plus ``external_loads``), and the drive force.

        The loads of an iterate are written here or, computed in the fused evaluation's
        compiled call (:mod:`railexu.cosim.fused`), by the vehicle's ``write_applied``.

        Parameters
        ----------
        vehicle : the vehicle adapter
        q, qt : the vehicle's coordinates and velocities
        t : float, time [s]
        drive : ndarray (3,) or None, the drive force if this iterate sampled it already [N]
            (None: sampled here)
        """
        F = self._F_ws
        wheelset_loads_core(self.out_wheel, F)
        if self.external_loads is not None:
            F = F.copy()
            F[:, 0:3] += np.asarray(self.external_loads(t), float).reshape(-1, 3)
        if drive is None:
            drive = self._drive_sample(vehicle, q, qt, t)
        vehicle.write_loads(F, drive)

    def on_iterate(self, vehicle, t: float, newton_it: int, q, qt) -> None:
        """Contact on the current Newton iterate ``newton_it`` (0-based) of the step to ``t``
        (or the step's last evaluation reused, :class:`IterateReuse`)."""
        ru = self.reuse
        ws = None
        if (ru is not None and not self._fresh_step
                and getattr(vehicle, "contact_linearized", False)):
            ws = vehicle.wheelset_states(q, qt)
            dx, dv = nominal_point_motion_core(self._ws, self._sign, self.kin.e0,
                                               self._r0, *ws, *self._wheel_buf)
            if dx <= ru.dx and dv <= ru.dv:
                self.n_reused += 1
                self._q_last = q
                return
        relax = self.relaxation.factor(newton_it)
        self.evaluate(vehicle, q, qt, t, relax=relax, full=(newton_it == 0 or self._fresh_step),
                      states=ws)
        self._fresh_step = False
        self._q_last = q

    def contact_jacobian(self, vehicle, q, qt, h_q: float = 1e-7, h_v: float = 1e-4):
        """The contact's Jacobian per wheelset, by finite differences of :meth:`evaluate` at
        the vehicle state ``(q, qt)`` (for :class:`railexu.vehicle.jacobian.ContactJacobian`).

        Each wheelset's contact load depends on its own state only, so all wheelsets are
        perturbed at once (nine evaluations): ``K = -dF/dx`` (3x3, global translation of the
        centre; the contact's rotational stiffness is left out: it works on the connector's
        Tait-Bryan angles and slowed the iteration down in measurements) and
        ``D = -d[F, M]/d[v, omega]`` (6x6, global velocity and angular velocity). The
        normal stiffness of the contacts and the creep forces dominate them; the differences
        of ``K`` also hold the gravitational stiffness (the contact angles' change with a
        lateral shift). With the closed form alone for ``K`` the curving pre-run of a start
        in the middle of the paper's curve ended off its equilibrium (measured).

        ``K`` is checked against the closed-form normal stiffness of the base state's contact
        points (:func:`railexu.contact.forces.normal_stiffness`, where the contact evaluator
        has ``out_reg``) by :func:`checked_stiffness`: a contact point that appears or merges
        with another within the step ``h_q`` is a jump of the force, and the difference
        across it is no stiffness. Measured on the paper's curve with the Jacobian every
        0.25 m (``railexu run paper_C1`` from 200 m): a vertical stiffness of ``3.3e11 N/m``
        for the third wheelset (its tread contacts have about ``2e9 N/m``) while the leading
        wheels were in two- and three-point contact, and Exudyn's Newton iteration of the
        curving pre-run failed within two steps; with the check that pre-run completes. On
        the paper's cases at the default update (every metre) the check replaces none: the
        full C1 run is bit-identical with and without it. The coupler's state (the last
        evaluation) is restored; the loads are not written.

        Parameters
        ----------
        vehicle : the vehicle adapter (``wheelset_states``, ``perturbed_states``)
        q, qt : the vehicle's coordinates and velocities
        h_q : float, position step [m]
        h_v : float, velocity [m/s] and angular velocity [rad/s] step

        Returns
        -------
        K (n_wheelsets, 3, 3) [N/m], D (n_wheelsets, 6, 6) [N s/m, N s, N m s/rad]
        """
        keep = (self.out_wheel.copy(), self.qyx.copy(), self.n_active.copy())

        def loads(qq, qqt):
            self.evaluate(vehicle, qq, qqt, 0.0, write=False, full=True)
            o = self.out_wheel
            return o[0::2, :6] + o[1::2, :6]
        f0 = loads(q, qt)
        n = self.layout.n_wheelsets
        reg = getattr(self.contact, "out_reg", None)    # the contact points of the base state
        if reg is not None:
            kw = normal_stiffness(reg)
            k_normal = kw[0::2] + kw[1::2]
        K = np.zeros((n, 3, 3))
        D = np.zeros((n, 6, 6))
        for a in range(3):
            K[:, :, a] = -(loads(*vehicle.perturbed_states(q, qt, "x", a, h_q))[:, 0:3]
                           - f0[:, 0:3]) / h_q
            D[:, :, a] = -(loads(*vehicle.perturbed_states(q, qt, "v", a, h_v)) - f0) / h_v
            vehicle.wheelset_states(q, qt)   # the base rotation for the angular velocity
            D[:, :, 3 + a] = -(loads(*vehicle.perturbed_states(q, qt, "w", a, h_v)) - f0) / h_v
        if reg is not None:
            K = checked_stiffness(K, k_normal)
        self.evaluate(vehicle, q, qt, 0.0, write=False, full=True)
        for a, k in zip((self.out_wheel, self.qyx, self.n_active), keep):
            a[...] = k
        return K, D

    # ------------------------------------------------------------------ (b) acceptance
    def last_rail_loads(self, t: float | None = None) -> RailLoads:
        """Contact loads on the rail sections from the last (accepted) evaluation.

        Returns
        -------
        RailLoads with ``sides (n,)``, ``s (n,)`` [m], ``force (n,3)`` [N] and ``moment (n,3)``
        [N m] about the rail cross-section centres, global components.
        """
        if t is None and self._accepted is not None:
            return self._accepted
        return RailLoads(t=float(t if t is not None else 0.0), sides=self._side.copy(),
                         s=self.kin.s_wheel.copy(), force=self.out_wheel[:, 6:9].copy(),
                         moment=self.out_wheel[:, 9:12].copy())

    def on_accept(self, vehicle, t: float, q, qt) -> StepRecord:
        """The vehicle accepted the step to ``t`` [s]: commit, advance the rails, record.

        Raises
        ------
        ClockError
            if ``t`` is not the previous accepted time plus ``dt``.
        """
        if self._q_last is None or (self.exact_post and not np.array_equal(q, self._q_last)):
            self.evaluate(vehicle, q, qt, t, write=True, full=False)
            self._q_last = q
        self.contact.commit()
        self._fresh_step = True
        if self.dt is None:
            raise ClockError("Coupler.dt is not set: the clock cannot be checked")
        expect = self._t_prev + self.dt
        if abs(t - expect) > 1e-9 * max(1.0, abs(expect)):
            raise ClockError(f"the vehicle accepted a step to t = {t:.12g} s; the rails are at "
                             f"{self._t_prev:.12g} s and step dt = {self.dt:.6g} s")
        loads = self.last_rail_loads(t)
        self._accepted = loads
        dt = t - self._t_prev
        self._t_prev = t
        adv = getattr(self.rails, "advance", None)
        if adv is not None:
            adv(t, loads)
        self.n_steps += 1
        k = self.kin
        rec = StepRecord(
            t=t, dt=dt, step=self.n_steps, layout=self.layout, s_ws=k.s_ws, y_ws=k.y_ws,
            aoa=k.aoa, spin=vehicle.spin(qt), ws_pos=vehicle.ws_pos, ws_rot=vehicle.ws_rot,
            s_wheel=k.s_wheel, wheel_pos=k.wheel_pos, out_wheel=self.out_wheel, qyx=self.qyx,
            n_active=self.n_active, flange_force=getattr(self.contact, "flange_force", None),
            contact_points=getattr(self.contact, "out_reg", None), rail=self.rail_state,
            loads=loads,
            drive_force=self.drive.force_value if self.drive is not None else 0.0,
            coupler_force=vehicle.coupler_forces(),
            finite=all_finite_core(np.asarray(q, float)), vehicle=vehicle)
        self.monitor(rec)
        for r in self.recorders:
            r(rec)
        if (self.jacobian_every is not None
                and abs(float(k.s_ws[0]) - self._s_jacobian) >= self.jacobian_every):
            self.update_contact_jacobian(vehicle, q, qt)
        return rec

    def update_contact_jacobian(self, vehicle, q, qt) -> None:
        """Measure the contact's Jacobian at ``(q, qt)`` (:meth:`contact_jacobian`) and hand
        it to the vehicle (``vehicle.set_contact_jacobian(K, D)``)."""
        vehicle.set_contact_jacobian(*self.contact_jacobian(vehicle, q, qt))
        self._s_jacobian = float(self.kin.s_ws[0])
        self.n_jacobians += 1
