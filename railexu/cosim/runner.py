"""Run a vehicle (or train) along a track: :func:`run_vehicle` -> :class:`VehicleRunResult`.

The run loop of the co-simulation: :func:`make_vehicle` builds the Exudyn vehicle
(:func:`railexu.vehicle.build_vehicle`), sets its initial state, joins it to the rails and
the contact with a :class:`~railexu.cosim.coupler.Coupler` and installs the Exudyn user
functions through :class:`~railexu.vehicle.adapter.ExudynVehicleAdapter`;
:func:`run_vehicle` integrates it.

Solver: Exudyn GeneralizedAlpha (spectral radius 0.8: mild numerical damping of the stiff
contact modes), EigenSparse, modified Newton, fixed step ``dt``
(:func:`railexu.vehicle.run.solver_settings`).

Initial state (static equilibrium, documented)
----------------------------------------------
1. The suspensions are preloaded with the weight they carry on level track, so the nominal
   ride heights are their static equilibrium (vehicle/model.py).
2. The whole vehicle is lowered at each wheelset by the static contact approach ``delta_0``:
   a 1-D Newton solve of ``sum_wheels Q(dz) = axle load`` with the real contact evaluation on the
   rails at the initial position (:func:`static_drop`).
3. Velocities: every body moves at ``v`` along the track tangent (yaw rate ``v kappa``), the
   wheelsets spin at ``v / r``, ``r`` the mean rolling radius of their static tread contacts
   (no initial longitudinal creepage).
4. The sprung bodies start at their quasi-static curving deflections
   (:func:`railexu.vehicle.run.curving_offsets`, per coach).
5. The contact loads of the initial state are written before the solver computes the initial
   accelerations.
"""
from __future__ import annotations

import time as _time
from dataclasses import dataclass, field

import numpy as np

import exudyn as exu

from .._validate import ParameterError, check_positive, check_range
from ..results import Results
from ..vehicle.adapter import ExudynVehicleAdapter
from ..vehicle.jacobian import ContactJacobian
from ..vehicle.model import build_vehicle
from ..vehicle.parameters import TrainParameters, VehicleParameters
from ..vehicle.rigid import RigidRails
from ..vehicle.run import curving_offsets, solver_settings
from .coupler import Coupler, IterateReuse
from .drive import SpeedDrive
from .interfaces import WheelLayout
from .monitor import InstabilityLimits, SimulationError
from .recording import ChannelRecorder, ProgressBar

__all__ = ["SimulationError", "VehicleRunResult", "run_vehicle", "static_drop", "make_vehicle",
           "rolling_radii", "train_layout"]


@dataclass
class VehicleRunResult(Results):
    """Channels of a vehicle run (paper's frame, conventions.py): a :class:`~railexu.results.Results`
    with the run's bookkeeping.

    Attributes
    ----------
    channels : dict of ndarray, the channels of :mod:`railexu.channels`
    wall_time : float, wall-clock time of the integration [s]
    n_steps : int, accepted steps
    dt : float, time step [s]
    callback_time : float, time spent in the user functions [s]
    n_contact_evaluations : int
    stop_reason : str or None
    """
    wall_time: float = 0.0
    n_steps: int = 0
    dt: float = 0.0
    callback_time: float = 0.0
    n_contact_evaluations: int = 0
    stop_reason: str | None = None
    info: dict = field(default_factory=dict)

    @property
    def time(self) -> np.ndarray:
        """Time channel [s]."""
        return self.channels["time"]


def train_layout(params: VehicleParameters, train: TrainParameters | None = None) -> WheelLayout:
    """The wheel layout of a coach or train.

    Parameters
    ----------
    params : VehicleParameters, the coach
    train : TrainParameters or None (one coach)
    """
    n_c = 1 if train is None else int(train.n_coaches)
    n_w = params.n_wheelsets
    return WheelLayout(n_c * n_w, tuple(c for c in range(n_c) for _ in range(n_w)))


def _offsets(params, train):
    return np.array(params.axle_offsets() if train is None else train.wheelset_offsets(params))


def static_drop(geometry, params: VehicleParameters, contact, rail_provider, s_lead: float,
                r0: float, n_iter: int = 12, train: TrainParameters | None = None) -> np.ndarray:
    """Static contact approach of each wheelset [m] (lowering below the nominal height r0).

    Solves ``Q_left(dz) + Q_right(dz) = W_axle`` per wheelset, wheelset centred and level, zero
    velocities; ``W_axle`` is the static axle load of the vehicle on level track.

    Parameters
    ----------
    geometry : TrackGeometry
    params : VehicleParameters
    contact : ContactEvaluator, for all wheels of the vehicle or train
    rail_provider : RailProvider
    s_lead : float, arc length of wheelset 1 [m]
    r0 : float, nominal rolling radius [m]
    n_iter : int, Newton iterations
    train : TrainParameters or None (one coach)
    """
    al = geometry.alignment
    lay = train_layout(params, train)
    s_ws = s_lead + _offsets(params, train)
    P0 = al.position(s_ws)
    A = al.frame(s_ws)
    W = params.axle_load
    dz = np.full(lay.n_wheelsets, 1e-4)
    s_w = np.repeat(s_ws, 2)
    WS = lay.wheel_ws
    rp, rf, rv, rw = rail_provider.sections(lay.wheel_side, s_w)
    zero = np.zeros((lay.n_wheels, 3))
    rot = A[WS]
    for _ in range(n_iter):
        def sumQ(d):  # noqa: E306
            pos = (P0 + (r0 - d)[:, None] * A[:, :, 2])[WS]
            out, qyx, _n = contact.evaluate(pos, rot, zero, zero, rp, rf, rv, rw)
            return qyx[0::2, 0] + qyx[1::2, 0]
        f0 = sumQ(dz) - W
        h = 1e-7
        df = (sumQ(dz + h) - W - f0) / h
        df = np.where(np.abs(df) < 1e3, 1e9, df)
        dz = dz - f0 / df
        dz = np.maximum(dz, 1e-7)
        if np.max(np.abs(f0)) < 1e-6 * W:
            break
    sumQ(dz)
    return dz


def rolling_radii(contact) -> np.ndarray:
    """Mean rolling radius of the tread contacts of each wheelset from the last evaluation [m].

    Falls back to ``contact.r0`` where the contact module exposes no radius.
    """
    try:
        from ..contact.detection import F_RHO
        det = contact.c._det
        rho = det[:, 0, F_RHO].reshape(-1, 2).mean(axis=1)
        if np.all(np.isfinite(rho)) and np.all(np.abs(rho - contact.r0) < 0.05):
            return rho
        n = rho.shape[0]
    except Exception:  # pragma: no cover - other contact implementations
        n = None
    return float(contact.r0) if n is None else np.full(n, float(contact.r0))


def _default_contact(geometry, params, train):
    from ..vehicle.contact_adapter import default_wheel_contact
    return default_wheel_contact(geometry, params,
                                 n_wheelsets=train_layout(params, train).n_wheelsets)


def make_vehicle(geometry, params: VehicleParameters, speed: float, s_start: float,
                 rail_provider=None, contact=None, limits=InstabilityLimits(),
                 drive_frequency: float = 0.3, static: bool = True, lateral_offset=None,
                 quasi_static_start: bool | str = True, dt: float | None = None,
                 train: TrainParameters | None = None, recorders=(), external_loads=None,
                 contact_jacobian: bool = True, contact_jacobian_every: float | None = 1.0,
                 contact_reuse: IterateReuse | None = None):
    """Build, place, equilibrate and couple the vehicle (not yet integrated).

    Parameters
    ----------
    geometry : TrackGeometry
    params : VehicleParameters, the coach
    speed : float, forward speed [m/s]
    s_start : float, arc length of wheelset 1 [m]
    rail_provider : RailProvider or None (rigid rails of ``geometry``)
    contact : ContactEvaluator or None (railexu.contact, S1002 on 60E1)
    limits : InstabilityLimits or None
    drive_frequency : float, natural frequency of the drive [Hz]
    static : bool, start from the static contact approach (:func:`static_drop`)
    lateral_offset : array (n_wheelsets,) or None, initial lateral wheelset shifts [m]
    quasi_static_start : bool, "lead_in" or "linear", True: start every body of a single coach
        at the quasi-static curving equilibrium of the start position
        (:func:`railexu.cosim.curving.quasi_static_curving_state`, a short damped pre-run on a
        uniform curve; nothing to do on straight level track; early in a transition the linear
        estimate; not with ``lateral_offset``, a disturbance of the centred state; a train
        starts from the linear estimate); "lead_in": the same, and early in a transition the
        end state of a lead-in pre-run on the real alignment; "linear": only the linear
        sprung-body estimate :func:`~railexu.vehicle.run.curving_offsets`; False: the nominal
        (centred) poses
    dt : float or None, time step [s] (the coupler's clock)
    train : TrainParameters or None (one coach)
    recorders : sequence of ``recorder(StepRecord)`` (after the channel recorder)
    external_loads : callable or None, ``f(t) -> (n_wheelsets, 3)`` extra forces [N]
    contact_jacobian : bool, put the contact's stiffness and damping into Exudyn's Newton
        Jacobian (:class:`~railexu.vehicle.jacobian.ContactJacobian`, measured at the initial
        state by :meth:`~railexu.cosim.coupler.Coupler.contact_jacobian`; the physics is
        unchanged, the Newton iteration converges in fewer contact evaluations)
    contact_jacobian_every : float or None, distance travelled by the leading wheelset between
        measurements of the contact's Jacobian [m] (None: once, at the initial state; the
        default 1 m: measured on the paper's curve, 200-204 m, 2.56 contact evaluations per
        step against 3.10 with one measurement and 7.89 without the connectors)
    contact_reuse : IterateReuse or None, later Newton iterates of a step reuse the step's last
        contact evaluation while the wheels hardly moved (with ``contact_jacobian`` only;
        :class:`~railexu.cosim.coupler.IterateReuse`); None: every iterate is evaluated

    Returns
    -------
    (VehicleModel, Coupler); ``coupler.vehicle`` is the installed ExudynVehicleAdapter and
    ``coupler.channel_recorder`` the ChannelRecorder
    """
    if rail_provider is None:
        rail_provider = RigidRails(geometry)
    if contact is None:
        contact = _default_contact(geometry, params, train)
    lay = train_layout(params, train)
    r0 = float(contact.r0)
    drop = static_drop(geometry, params, contact, rail_provider, s_start, r0,
                       train=train) if static else 0.0
    rho = rolling_radii(contact) if static else None
    sprung = None
    if quasi_static_start:
        spacing = 0.0 if train is None else train.coach_spacing
        n_c = 1 if train is None else train.n_coaches
        sprung = [curving_offsets(geometry, params, s_start - c * spacing if c else s_start, speed)
                  for c in range(n_c)]
    model = build_vehicle(geometry, params, s_lead=s_start, speed=speed, r0=r0,
                          wheelset_drop=drop, rolling_radius=rho, lateral_offset=lateral_offset,
                          sprung_offsets=sprung if sprung is None or len(sprung) > 1 else sprung[0],
                          train=train)
    if (quasi_static_start in (True, "lead_in") and lateral_offset is None and train is None
            and speed > 0):
        from .curving import quasi_static_curving_state
        qs = quasi_static_curving_state(
            geometry, params, contact, s_start, speed,
            transition="lead_in" if quasi_static_start == "lead_in" else "linear")
        if qs is not None:
            qs.apply(model, drop)
    jac = ContactJacobian(model, geometry.alignment) if contact_jacobian else None
    model.mbs.Assemble()
    cl = geometry.alignment.kernel_data
    M = params.total_mass * (1 if train is None else train.n_coaches)
    drive = SpeedDrive(cl, M, speed, model.s_bodies["carbody"][0], drive_frequency)
    channels = ChannelRecorder(cl)
    coup = Coupler(rail_provider, contact, cl, lay, np.array(model.s_bodies["wheelset"], float),
                   dt, drive=drive, limits=limits, external_loads=external_loads,
                   recorders=[channels, *recorders], reuse=contact_reuse)
    coup.channel_recorder = channels
    adapter = ExudynVehicleAdapter(model, coup, jacobian=jac)
    adapter.install()
    if jac is not None:
        sd = model.mbs.systemData
        q, qt = sd.GetODE2Coordinates(), sd.GetODE2Coordinates_t()
        coup.update_contact_jacobian(adapter, q, qt)
        coup.evaluate(adapter, q, qt, 0.0)   # the initial loads, connectors cancelled
        coup.jacobian_every = contact_jacobian_every
    coup.vehicle = adapter
    model.static_drop = drop
    return model, coup


def run_vehicle(geometry, params: VehicleParameters | None = None, speed: float = 110 / 3.6,
                s_start: float = -10.0, s_end: float = 320.0, dt: float = 2e-4,
                rail_provider=None, progress: bool = True, contact=None,
                limits: InstabilityLimits | None = InstabilityLimits(),
                spectral_radius: float = 0.8, newton_tol: float | None = None,
                external_loads=None, lateral_offset=None,
                quasi_static_start: bool | str = True, recorders=(),
                train: TrainParameters | None = None,
                contact_jacobian: bool = True,
                contact_reuse: IterateReuse | None = IterateReuse()) -> VehicleRunResult:
    """Run the vehicle (or train) at constant speed from ``s_start`` to ``s_end`` (leading
    wheelset).

    Parameters
    ----------
    geometry : TrackGeometry, the track (alignment + rail layout)
    params : VehicleParameters or None, vehicle data of a coach (None: the bundled coach)
    speed : float, forward speed [m/s] (110 km/h default)
    s_start, s_end : float, arc length of wheelset 1 at start and end [m]
    dt : float, fixed time step [s]
    rail_provider : RailProvider or None, None -> RigidRails(geometry)
    progress : bool, show a tqdm bar (simulated time, distance, steps/s)
    contact : ContactEvaluator or None, None -> the railexu.contact evaluation
    limits : InstabilityLimits or None, stop criteria
    spectral_radius : float, GeneralizedAlpha rho_inf [-]
    newton_tol : float or None, Newton relative tolerance [-] (None: 1e-4 with the contact
        Jacobian, 1e-6 without; with the contact's stiffness in the iteration matrix 1e-4
        leaves a residual of a few N against wheel loads of 60-90 kN, measured on the
        paper's curve: the wheel forces differ from those at 1e-6 by < 50 N, 0.05 %)
    external_loads : callable or None, ``f(t) -> (n_wheelsets, 3)`` extra global forces on the
        wheelsets [N] (tests: derailment by a lateral push); added to the contact forces
    lateral_offset : array (n_wheelsets,) or None, initial lateral shift of the wheelsets [m]
    quasi_static_start : bool, "lead_in" or "linear", the initial state in a curve (see
        :func:`make_vehicle`)
    recorders : sequence of callables ``recorder(StepRecord)``, called after every accepted
        step (e.g. intermediate result flushes, visualisation frames)
    train : TrainParameters or None, a train of coaches (None: one coach)
    contact_jacobian : bool, the contact's stiffness and damping in Exudyn's Newton Jacobian
        (:func:`make_vehicle`); with it Exudyn updates the Jacobian once per step
        (``modifiedNewtonJacUpdatePerStep``)
    contact_reuse : IterateReuse or None, later Newton iterates of a step reuse the step's
        last contact evaluation while the wheels hardly moved (with ``contact_jacobian``;
        :class:`~railexu.cosim.coupler.IterateReuse`, default 1 nm and 10 um/s); None: every
        iterate is evaluated

    Returns
    -------
    VehicleRunResult

    Raises
    ------
    SimulationError
        on instability; ``err.result`` holds the channels recorded so far.
    """
    if params is None:
        params = VehicleParameters.default()
    check_positive("speed", speed, "m/s")
    check_positive("dt", dt, "s")
    check_range("dt", dt, 1e-6, 5e-3, "s")
    al = geometry.alignment
    if not (al.s_min <= s_start < s_end <= al.s_max):
        raise ParameterError(f"s_start = {s_start:.6g}, s_end = {s_end:.6g} are invalid: need "
                             f"{al.s_min:.6g} <= s_start < s_end <= {al.s_max:.6g} [m]")
    rear = s_start + float(min(_offsets(params, train)))
    if rear < al.s_min:
        raise ParameterError(f"s_start = {s_start:.6g} is invalid: the rear wheelset would be at "
                             f"{rear:.6g} m, before the track start {al.s_min:.6g} m")
    t_end = (s_end - s_start) / speed
    if newton_tol is None:
        newton_tol = 1e-4 if contact_jacobian else 1e-6
    ss = solver_settings(dt, t_end, spectral_radius, newton_tol,
                         jacobian_updates="eager" if contact_jacobian else "exudyn")
    n_steps = ss.timeIntegration.numberOfSteps
    bar = ProgressBar(n_steps, dt) if progress else None
    model, coup = make_vehicle(geometry, params, speed, s_start, rail_provider, contact, limits,
                               lateral_offset=lateral_offset,
                               quasi_static_start=quasi_static_start, dt=dt, train=train,
                               recorders=[*recorders, *([bar] if bar is not None else [])],
                               external_loads=external_loads, contact_jacobian=contact_jacobian,
                               contact_reuse=contact_reuse)
    t0 = _time.perf_counter()
    err = None
    try:
        ok = model.mbs.SolveDynamic(ss, solverType=exu.DynamicSolverType.GeneralizedAlpha)
        if ok is False and coup.stop_reason is None:
            err = "Exudyn solver failed (Newton did not converge)"
    except Exception as exc:  # Exudyn raises on Newton failure / user-function errors
        err = f"Exudyn solver failed: {exc}"
    wall = _time.perf_counter() - t0
    if bar is not None:
        bar.close()
    ch = coup.channel_recorder.arrays()
    res = VehicleRunResult(channels=ch, wall_time=wall, n_steps=len(ch.get("time", [])), dt=dt,
                           callback_time=coup.vehicle.callback_time,
                           n_contact_evaluations=coup.n_eval,
                           stop_reason=coup.stop_reason or err,
                           info={"static_drop": np.asarray(model.static_drop),
                                 "speed": speed, "s_start": s_start, "s_end": s_end,
                                 "n_wheelsets": coup.layout.n_wheelsets,
                                 "n_coaches": 1 if train is None else train.n_coaches,
                                 "n_rotvec_resets": coup.vehicle.rotvec_reset.n_resets,
                                 "n_relaxed": coup.relaxation.n_relaxed,
                                 "n_reused": coup.n_reused})
    if coup.stop_reason is not None:
        raise SimulationError(f"vehicle run stopped: {coup.stop_reason}", res)
    if err is not None:
        raise SimulationError(f"vehicle run stopped: {err}", res)
    if res.n_steps and not np.all(np.isfinite(ch["Q_ws1_left"])):
        raise SimulationError("vehicle run stopped: non-finite contact forces", res)
    return res
