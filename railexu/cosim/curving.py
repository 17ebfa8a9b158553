"""The quasi-static curving equilibrium of the coach: the initial state of a run that starts in a curve.

Method (measured and chosen, see :func:`quasi_static_curving_state`)
--------------------------------------------------------------------
The steady curving state is the steady-state solution of the vehicle's own equations, the same
multibody model, contact and creep forces the run integrates. It is found by a short *pre-run*:

1. a uniform track with the curvature ``kappa`` and the cant ``h`` at the car-body centre of the
   start position (an :class:`~railexu.geometry.Alignment` with one constant-curvature,
   constant-cant stretch, the start's rail layout, rigid rails);
2. the coach starts on it from the linear estimate of the sprung-body deflections
   (:func:`~railexu.vehicle.run.curving_offsets`) and runs ``duration`` seconds at the run's speed;
   its lateral modes (wheelsets on the flange, yaw of the bogies, car-body sway and roll) are
   damped by the suspension and the creep forces, so the state at the end is the equilibrium
   (its residual, the largest lateral velocity of a wheelset relative to the track, is reported);
3. the pose and velocity of every body *relative to the track frame at its arc length*
   (lateral and vertical offsets, yaw, roll and pitch; the velocities in the track frame) are
   carried over to the bodies of the real run at their arc lengths. On a uniform curve the
   steady state is the same at every arc length, so the transfer is exact there. The vertical
   offsets follow the static contact approach of the real rails (flexible track: the deflected
   rails), so the wheels start in contact with the real rails.

The pre-run is solved like a run, with the contact's stiffness and damping in the Newton
Jacobian (and the run's Newton tolerance). Without them (modified Newton, tolerance 1e-6) the
pre-run spent about 9 contact evaluations per step in the relaxed iterations of
:class:`~railexu.cosim.coupler.NewtonRelaxation`, and whether the leading wheelset then settled
on the flange or kept chattering depended on round-off: the same curve start (s = 268 m in the
paper's curve) ended with a residual lateral wheelset velocity of 3e-5 m/s or 0.04 m/s and a
start transient of 1.06 or up to 7 times the steady wheel forces, depending on the table steps
of the centreline and rails. With the contact Jacobian it ended at 3e-5 m/s and 1.06 for each
of the centreline table steps tried (0.5, 1 and 2 m), in 13 s instead of 32 s of wall time
(2 s pre-run).

A start on straight, level track (zero curvature and cant under every body) needs no pre-run:
the centred, static state is its equilibrium. A start early in a transition (the curvature under
the wheelsets varying by more than 30 % of its largest value) keeps the linear sprung-body
estimate by default: there the uniform curve's state, carried into the twisted transition, was
measured to excite a car-body bounce (sum of the wheel loads up to 17 % off the weight for a
second on the flexible track), worse than the linear start. The named option
``transition="lead_in"`` (case key ``run.transition_start``) runs a lead-in on the real
alignment instead and starts from its end state; see :func:`quasi_static_curving_state`.

Cost (measured on this machine, 2 cores, the bundled coach at 110 km/h): a pre-run of 1.0 s at
``dt = 5e-4 s`` takes about 4 s of wall time, paid once per run. A Newton solve of the steady
rolling equations was not used: it needs the Jacobian of the full contact (flange contact makes
it non-smooth) and a second formulation of the vehicle's equations; the pre-run solves the
model's own equations with its own contact.
"""
from __future__ import annotations

import time as _time
from dataclasses import dataclass, field

import numpy as np

import exudyn as exu

from .._validate import check_choice, check_positive
from ..case import TRANSITION_STARTS
from ..geometry.rotations import matrix_to_rotvec
from ..vehicle.model import VehicleModel
from ..vehicle.parameters import VehicleParameters

__all__ = ["CurvingState", "quasi_static_curving_state"]

_GROUPS = ("carbody", "bogie", "wheelset", "axlebox")


@dataclass(frozen=True)
class CurvingState:
    """Quasi-static curving state of the coach relative to the track (see module docstring).

    Attributes
    ----------
    offset : dict of ndarray (n, 3), body centre relative to the centreline point at its arc
        length, in the track frame (longitudinal, lateral left +, normal) [m]
    rotation : dict of ndarray (n, 3, 3), body rotation relative to the track frame [-]
    velocity : dict of ndarray (n, 3), body velocity in the track frame [m/s]
    omega : dict of ndarray (n, 3), angular velocity in the track frame [rad/s]
    ds : dict of ndarray (n,), arc length of each body minus its nominal arc length (the
        pre-run's, less the common advance of the wheelsets) [m]: with it the transfer moves the
        vehicle as one rigid body along a uniform curve, so the joints stay closed
    drop : ndarray (n_wheelsets,), static contact approach of the wheelsets on the pre-run's rigid rails [m]
    info : dict, ``kappa`` [1/m], ``cant`` [m], ``speed`` [m/s], ``duration`` [s],
        ``wall_time`` [s], ``residual_lateral_velocity`` [m/s], ``method`` (uniform curve or
        lead-in), ``s_pre`` (the pre-run's start and end arc lengths of the leading wheelset [m])
    """
    offset: dict
    rotation: dict
    velocity: dict
    omega: dict
    ds: dict
    drop: np.ndarray
    info: dict = field(default_factory=dict)

    def apply(self, model: VehicleModel, drop=None) -> None:
        """Set the initial poses and velocities of a built (not yet assembled) coach.

        Each body is placed at its nominal arc length (plus :attr:`ds`) with its offsets and rotation relative to
        the track frame there; the suspension markers stay where :func:`build_vehicle` placed
        them (nominal geometry), so the suspensions start deflected as in the equilibrium.

        Parameters
        ----------
        model : VehicleModel, from :func:`~railexu.vehicle.model.build_vehicle`, before
            ``mbs.Assemble()``
        drop : array (n_wheelsets,) or None, static contact approach of the wheelsets on the real rails
            [m]; the bodies are lowered by its difference from the pre-run's (each wheelset and
            its axleboxes by their own, a bogie by the mean of its wheelsets, the car body by
            the mean of all)
        """
        al = model.geometry.alignment if hasattr(model.geometry, "alignment") else model.geometry
        n_ws, n_bg = len(model.nodes["wheelset"]), len(model.nodes["bogie"])
        dd = np.zeros(n_ws) if drop is None else \
            np.broadcast_to(np.asarray(drop, float), (n_ws,)) - self.drop
        dz = {"carbody": np.array([dd.mean()]), "bogie": dd.reshape(n_bg, -1).mean(axis=1),
              "wheelset": dd, "axlebox": np.repeat(dd, 2)}
        mbs = model.mbs
        for g in _GROUPS:
            s = np.asarray(model.s_bodies[g], float) + self.ds[g]
            P, A = al.position(s), al.frame(s)
            for k, n in enumerate(model.nodes[g]):
                d = self.offset[g][k] - np.array([0.0, 0.0, dz[g][k]])
                p = P[k] + A[k] @ d
                R = A[k] @ self.rotation[g][k]
                v = A[k] @ self.velocity[g][k]
                # the rotation enters as initial coordinates on the nominal reference rotation
                # (as in a running model): ref + q = log(R)
                ref = np.asarray(mbs.GetNodeParameter(n, "referenceCoordinates"), float)
                mbs.SetNodeParameter(n, "referenceCoordinates", list(p) + list(ref[3:]))
                mbs.SetNodeParameter(n, "initialCoordinates",
                                     [0.0, 0.0, 0.0] + list(matrix_to_rotvec(R) - ref[3:]))
                w = R.T @ (A[k] @ self.omega[g][k])
                mbs.SetNodeParameter(n, "initialVelocities", list(v) + list(w))


def _straight_level(al, s: np.ndarray, tol: float = 1e-9) -> bool:
    return bool(np.all(np.abs(al.curvature_at(s)) < tol) and np.all(np.abs(al.cant_at(s)) < tol))


def _uniform(al, s: np.ndarray, rel: float = 0.3) -> bool:
    """The curvature under the wheelsets ``s`` [m] varies by at most ``rel`` of its largest
    value (a curve, or the end of a transition next to it)."""
    k = al.curvature_at(s)
    return bool(np.ptp(k) <= rel * np.max(np.abs(k)) + 1e-12)


#: relative Newton tolerance of the pre-run [-]. Exudyn's criterion is relative to the residual
#: at the start of each step, which vanishes as the pre-run settles, so that the run's tolerance
#: (1e-4) asks for the contact's noise floor there: measured on the paper's case from s = 200 m,
#: 5-6 Newton iterations per step at 1e-4, and a failed step (relative error 1.17e-4 after 25
#: iterations) after a change of the rigid rails' geometry by 5e-11 m; at 1e-3 4.0 iterations
#: per step and no failure. The pre-run's end state is checked by the start transient of the run
#: (tests/test_vehicle_curving.py).
PRE_RUN_NEWTON_TOL = 1e-3

#: length of the lead-in pre-run on the real alignment for a start early in a transition [m]
LEAD_IN = 40.0


def quasi_static_curving_state(geometry, params: VehicleParameters, contact, s_lead: float,
                               speed: float, duration: float = 2.0, dt: float = 1e-3,
                               damping_factor: float = 4.0, transition: str = "linear",
                               lead_in: float = LEAD_IN) -> CurvingState | None:
    """The quasi-static curving state of the coach at a start position, by a damped pre-run.

    Parameters
    ----------
    geometry : TrackGeometry, the run's track (alignment and rail layout)
    params : VehicleParameters, vehicle data
    contact : WheelContact, the run's contact evaluation (its state is reset afterwards)
    s_lead : float, arc length of the leading wheelset at the start [m]
    speed : float, forward speed [m/s]
    duration : float, length of the pre-run on a uniform curve [s]
    dt : float, time step of the pre-run [s]
    damping_factor : float, factor on the secondary lateral and vertical dampers during the
        pre-run [-] (the equilibrium does not depend on the dampers: on a uniform curve no
        suspension element moves in the steady state; the factor only damps the slow car-body
        sway mode, about 0.45 Hz, which otherwise decays over several seconds)
    transition : {"linear", "lead_in"}, early in a transition (see Returns): no pre-run (the
        caller keeps the linear sprung-body estimate) or the lead-in on the real alignment
    lead_in : float, length of the lead-in [m]

    Returns
    -------
    CurvingState, or None where every body stands on straight, level track (the centred static
    state is the equilibrium there) or, with ``transition="linear"``, early in a transition.
    Where the curvature under the wheelsets varies by at most 30 % of its largest value (a
    curve, or the end of a transition next to it) the pre-run runs ``duration`` on a uniform
    curve with the curvature and cant at the car-body centre. Early in a transition (more than
    30 %) that state was measured to excite a car-body bounce (paper's alignment, s = 150 m,
    curvature 1/1143 to 1/3008 1/m along the coach: the sum of the wheel loads up to 17 % off
    the weight), and the linear estimate leaves the wheelsets centred, 6.8 mm off the lateral
    position of a run that entered the transition from the straight (rigid rails, the leading
    outer wheel's Y up to 232 kN off 3-6 m after the start). With ``transition="lead_in"`` the
    pre-run runs the last ``lead_in`` metres before the start on the real alignment and rigid
    rails (or from where the coach fits on the alignment), from the linear estimate, with the
    run's dampers, and the run starts from the state the coach arrives with: measured there,
    the leading wheelset within 0.02 mm and its outer wheel's Y within 2.5 kN of the run from
    the straight (``tests/test_vehicle_curving.py``). A shift of about 3 kN of load between the
    leading wheelset's two wheels against that run remains for as long as the run lasts (the
    lead-in's length, 40 or 100 m, its time step and its Newton tolerance do not change it; its
    cause is not isolated).

    Notes
    -----
    The pre-run on a uniform curve starts from the linear sprung-body estimate of
    :func:`~railexu.vehicle.run.curving_offsets`. See the module docstring for the method and
    its cost.
    """
    from ..geometry import Alignment, TrackGeometry
    from ..vehicle.rigid import RigidRails
    from .runner import run_vehicle

    check_positive("duration", duration, "s")
    check_positive("damping_factor", damping_factor, "-")
    check_positive("speed", speed, "m/s")
    check_positive("lead_in", lead_in, "m")
    check_choice("transition", transition, TRANSITION_STARTS)
    al = geometry.alignment
    x = np.array(params.axle_offsets())
    s_all = np.concatenate([s_lead + x, [s_lead + x.mean()]])
    if _straight_level(al, s_all):
        return None
    t0 = _time.perf_counter()
    sc = np.atleast_1d(s_lead + x.mean())
    kap = float(al.curvature_at(sc)[0])
    h = float(al.cant_at(sc)[0])
    length = float(x.max() - x.min())
    uniform = _uniform(al, s_lead + x)
    if not uniform and transition == "linear":
        return None
    if uniform:
        s0 = length + 5.0
        s1 = s0 + speed * duration
        L = s1 + 10.0
        al_p = Alignment(stations=[0.0, L], curvature=[kap, kap], cant=[h, h],
                         grade=[0.0, 0.0], cant_base=al.cant_base)
        geo_p = TrackGeometry(al_p, geometry.layout)
        damping = damping_factor
        method = "damped pre-run on a uniform curve"
    else:
        # the rear wheelset (at x.min() behind the leading one) and 5 m more on the alignment
        s1 = float(s_lead)
        s0 = max(s1 - float(lead_in), al.s_min - float(x.min()) + 5.0)
        if s1 - s0 < 1.0:
            return None     # no room for a lead-in on the alignment: the linear estimate
        al_p, geo_p = al, geometry
        damping = 1.0
        method = "lead-in on the real alignment"
        duration = (s1 - s0) / speed
    pre = params if damping == 1.0 else params.with_overrides(
        {"secondary.cy": damping * params.secondary.cy,
         "secondary.cz": damping * params.secondary.cz})
    grab = {}

    def keep(rec):
        grab["m"] = rec.vehicle.model
    contact.reset_state()
    run_vehicle(geo_p, pre, speed=speed, s_start=s0, s_end=s1, dt=dt,
                rail_provider=RigidRails(geo_p), progress=False, contact=contact,
                quasi_static_start="linear", recorders=(keep,), newton_tol=PRE_RUN_NEWTON_TOL)
    model = grab["m"]
    mbs = model.mbs
    OV = exu.OutputVariableType
    off, rot, vel, om, sb = {}, {}, {}, {}, {}
    for grp in _GROUPS:
        off[grp], rot[grp], vel[grp], om[grp], sb[grp] = [], [], [], [], []
        for n in model.nodes[grp]:
            p = np.asarray(mbs.GetNodeOutput(n, OV.Position), float)
            R = np.asarray(mbs.GetNodeOutput(n, OV.RotationMatrix), float).reshape(3, 3)
            v = np.asarray(mbs.GetNodeOutput(n, OV.Velocity), float)
            w = np.asarray(mbs.GetNodeOutput(n, OV.AngularVelocityLocal), float)
            s = al_p.project(p)
            sb[grp].append(float(s[0]))
            P, A = al_p.position(s)[0], al_p.frame(s)[0]
            off[grp].append(A.T @ (p - P))
            rot[grp].append(A.T @ R)
            vel[grp].append(A.T @ v)
            om[grp].append(A.T @ (R @ w))
        off[grp], rot[grp] = np.array(off[grp]), np.array(rot[grp])
        vel[grp], om[grp] = np.array(vel[grp]), np.array(om[grp])
    # the wheelsets start at spin angle 0, the orientation of their axleboxes (the wheels are
    # axisymmetric)
    rot["wheelset"] = rot["axlebox"][0::2].copy()
    ds = {grp: np.array(sb[grp]) - np.asarray(model.s_bodies[grp], float) for grp in _GROUPS}
    # the common advance (uniform curve: the pre-run's travel; lead-in: s1 - s0 plus the last
    # step's overshoot) leaves the bodies' arc lengths relative to each other
    adv = float(np.mean(ds["wheelset"]))
    ds = {grp: d - adv for grp, d in ds.items()}
    res_v = float(np.max(np.abs(vel["wheelset"][:, 1])))
    info = {"kappa": kap, "cant": h, "speed": float(speed), "duration": float(duration),
            "dt": float(dt), "damping_factor": float(damping),
            "wall_time": _time.perf_counter() - t0, "residual_lateral_velocity": res_v,
            "method": method, "s_pre": (float(s0), float(s1))}
    if uniform:
        drop = np.asarray(model.static_drop, float).copy()
    else:
        # the pre-run's vertical state is that of the rigid rails at s1 = s_lead, not at its
        # own start: the bodies are lowered by the real rails' static approach less this
        from .runner import static_drop
        drop = np.asarray(static_drop(geometry, params, contact, RigidRails(geometry), s_lead,
                                      float(contact.r0)), float)
        contact.reset_state()
    return CurvingState(offset=off, rotation=rot, velocity=vel, omega=om, ds=ds, drop=drop,
                        info=info)
