"""Exudyn model of the four-axle coach: car body, 2 bogie frames, 4 wheelsets, 8 axleboxes.

Topology (the reference paper's Figures 6-7)
--------------------------------------------
* 15 rigid bodies on ``NodeRigidBodyRotVecLG`` nodes (Lie-group rotation vector: singularity
  free for the spinning wheelsets and, measured here, about 3x faster than Euler parameters).
  Coordinates are the displacement and the rotation vector ``theta``; the rotation is
  ``R = exp(theta_ref + theta)``; velocity coordinates are the global translational velocity and
  the *body-fixed* angular velocity.
* 8 revolute joints wheelset <-> axlebox (``GenericJoint``, rotation about the axle free).
* primary suspension, one ``RigidBodySpringDamper`` per axlebox (bogie-frame axes): kx, ky, kz,
  cx, cy, cz and a guide-arm pitch stiffness that keeps the axlebox from turning with the wheel.
* secondary suspension, one ``RigidBodySpringDamper`` per bogie at the secondary height at the
  bogie centre, equivalent to the two side springs (lateral half-spacing ``b_s``) and the two
  yaw dampers (half-spacing ``b_y``) for small relative rotations:
  translational ``2 kx, 2 ky, 2 kz``; roll ``2 kz b_s^2 + k_antiroll``; pitch ``0``;
  yaw ``2 kx b_s^2``; damping: ``2 c_yaw`` longitudinal, ``cy`` lateral, ``2 cz`` vertical,
  roll ``2 cz b_s^2``, yaw ``2 c_yaw b_y^2``.
* springs are preloaded (``offset``) with the static weight they carry on level track, so the
  nominal ride heights are the static equilibrium.

Placement (the suspension's neutral position is the nominal geometry): the wheelset centres
sit on the centreline at their arc lengths, ``r0`` above the top of rail along the running-plane
normal (minus the static contact approach); each bogie frame lies on the chord of its two
wheelsets (x along the chord, z the mean running-plane normal), the car body on the chord of the
two bogie centres; wheelsets and axleboxes take their bogie's orientation. Every body moves at
``v`` along its x axis with the yaw rate ``v kappa``; wheelsets spin at ``v / r``.
"""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

import exudyn as exu
from exudyn import itemInterface as ii

from .._validate import ParameterError, check_finite, check_nonnegative
from ..geometry.rotations import matrix_to_rotvec
from .parameters import G_ACC, TrainParameters, VehicleParameters

__all__ = ["VehicleModel", "build_vehicle"]


@dataclass
class VehicleModel:
    """A built Exudyn vehicle system and the indices the coupling needs.

    Attributes
    ----------
    SC, mbs : exudyn SystemContainer and MainSystem
    params : VehicleParameters
    s_bodies : dict, arc length of each body at build time [m]
    nodes, bodies : dict of lists, ``"carbody"`` (1), ``"bogie"`` (2), ``"wheelset"`` (4),
        ``"axlebox"`` (8)
    ws_markers : list of 4 wheelset centre markers
    load_object : object index of the applied forces: one ``ObjectGenericODE2`` without
        matrices over the nodes ``load_nodes``, whose ``forceVector`` holds the generalized
        forces of gravity on every body (``load_base``) plus those of the coupling's forces
        and torques on the wheelset centres and of the drive on the leading car body (one
        parameter write per iterate; a global force at a node's centre is the generalized
        force on its displacement coordinates, a global torque ``tau`` the generalized force
        ``R^T tau`` on its rotation coordinates:
        :func:`railexu.vehicle.adapter.generalized_loads_core`)
    load_nodes : list of node indices of ``load_object``: the wheelset nodes (in wheelset
        order), the leading car body's node, then the other bodies' nodes
    load_base : ndarray (6 len(load_nodes),), the generalized forces of gravity [N]
    gravity_forces : dict, node -> weight of its body (3,) [N]
    ws_coord_index : ndarray (4,) int, first ODE2 index of each wheelset node
    ws_ref : ndarray (4,6), reference coordinates (position, rotation vector) of the wheelsets
    cb_coord_index : int, first ODE2 index of the car-body node
    cb_ref : ndarray (6,), car-body reference coordinates
    joints : list of 8 revolute-joint object indices
    r0 : float, nominal rolling radius used for the placement and the spin [m]
    """
    SC: object
    mbs: object
    params: VehicleParameters
    geometry: object
    s_lead: float
    speed: float
    r0: float
    nodes: dict = field(default_factory=dict)
    bodies: dict = field(default_factory=dict)
    ws_markers: list = field(default_factory=list)
    load_object: int = -1
    load_nodes: list = field(default_factory=list)
    load_base: np.ndarray = None
    gravity_forces: dict = field(default_factory=dict)
    joints: list = field(default_factory=list)
    primary: list = field(default_factory=list)
    secondary: list = field(default_factory=list)
    ws_coord_index: np.ndarray = None
    ws_ref: np.ndarray = None
    cb_coord_index: int = -1
    cb_ref: np.ndarray = None
    all_coord_index: dict = field(default_factory=dict)
    s_bodies: dict = field(default_factory=dict)
    n_coaches: int = 1
    train: object = None
    bogie_x: list = field(default_factory=list)
    bogie_coach: list = field(default_factory=list)
    couplers: list = field(default_factory=list)

    def body_names(self):
        """``[(name, node), ...]`` of all bodies: car bodies, bogies, wheelsets, axleboxes,
        each leading first and numbered over the train (``carbody`` for a single coach,
        ``carbody1..n`` for a train; ``bogie{j}``, ``wheelset{i}``, ``axlebox{i}_{side}``)."""
        out = []
        cbs = self.nodes.get("carbody", [])
        for c, n in enumerate(cbs):
            out.append(("carbody" if len(cbs) == 1 else f"carbody{c + 1}", n))
        for j, n in enumerate(self.nodes.get("bogie", [])):
            out.append((f"bogie{j + 1}", n))
        for i, n in enumerate(self.nodes.get("wheelset", [])):
            out.append((f"wheelset{i + 1}", n))
        for a, n in enumerate(self.nodes.get("axlebox", [])):
            out.append((f"axlebox{a // 2 + 1}_{('left', 'right')[a % 2]}", n))
        return out

    @property
    def n_ode2(self) -> int:
        """Number of ODE2 coordinates of the system."""
        return int(self.mbs.systemData.GetODE2Coordinates().size)


def _frame_at(geometry, s):
    al = geometry.alignment if hasattr(geometry, "alignment") else geometry
    return al.position(np.atleast_1d(s))[0], al.frame(np.atleast_1d(s))[0], \
        float(al.curvature_at(np.atleast_1d(s))[0])


def build_vehicle(geometry, params: VehicleParameters, s_lead: float, speed: float = 0.0,
                  r0: float | None = None, wheelset_drop: float | np.ndarray = 0.0,
                  gravity: float = G_ACC, fix_wheelsets: bool = False,
                  rolling_radius=None, lateral_offset=None,
                  sprung_offsets=None, train: TrainParameters | None = None) -> VehicleModel:
    """Build the coach, or a train of coaches, in a new Exudyn system (not yet assembled).

    Parameters
    ----------
    geometry : TrackGeometry or Alignment, the track (only the centreline is used here)
    params : VehicleParameters, vehicle data (of each coach)
    s_lead : float, arc length of the leading wheelset (wheelset 1) [m]
    speed : float, forward speed of the initial state [m/s]
    r0 : float or None, rolling radius for placement and spin [m]; None -> params' wheel_radius
    wheelset_drop : float or array (n,), lowering of the whole vehicle at each of the ``n``
        wheelsets of the train below the nominal height ``r0`` (the static contact approach;
        the rest of the vehicle follows the mean) [m]
    gravity : float, gravitational acceleration [m/s^2]
    fix_wheelsets : bool, fix the wheelsets to ground (for eigen-analysis of the suspension)
    rolling_radius : array (n,) or None, rolling radius giving the initial spin ``v / r`` of
        each wheelset [m]; None -> r0
    lateral_offset : array (n,) or None, initial lateral shift of each wheelset (with its
        axleboxes) along the running-plane lateral axis, positive to the left [m]; the suspension
        neutral positions stay nominal, so the shift is a disturbance
    sprung_offsets : dict, list of dict (one per coach) or None, initial deflections of the
        sprung bodies from their nominal (neutral) poses in their own axes:
        ``{"carbody": (dy, droll), "bogie": dy}`` [m, rad]; used to start a curve run near its
        quasi-static state (see run.curving_offsets)
    train : TrainParameters or None, a train of identical coaches (None: one coach); the
        couplers are added after the coaches, the drive acts on the leading car body

    Returns
    -------
    VehicleModel
    """
    if not isinstance(params, VehicleParameters):
        raise ParameterError(f"params = {type(params).__name__} is invalid: must be VehicleParameters")
    check_finite("s_lead", s_lead, "m")
    check_nonnegative("speed", speed, "m/s")
    train = TrainParameters() if train is None else train
    train.check_fits(params)
    g = params.geometry
    r0 = float(g.wheel_radius if r0 is None else r0)
    n_c = int(train.n_coaches)
    n_w = params.n_wheelsets
    n_all = n_c * n_w
    drop = np.broadcast_to(np.asarray(wheelset_drop, float), (n_all,)).copy()
    rr = np.broadcast_to(np.asarray(r0 if rolling_radius is None else rolling_radius, float),
                         (n_all,))
    y_off = np.zeros(n_all) if lateral_offset is None else \
        np.broadcast_to(np.asarray(lateral_offset, float), (n_all,))
    if sprung_offsets is None or isinstance(sprung_offsets, dict):
        sprung = [sprung_offsets] * n_c
    else:
        sprung = list(sprung_offsets)
        if len(sprung) != n_c:
            raise ParameterError(f"sprung_offsets has {len(sprung)} entries: need one per coach "
                                 f"({n_c})")
    SC = exu.SystemContainer()
    mbs = SC.AddSystem()
    model = VehicleModel(SC=SC, mbs=mbs, params=params, geometry=geometry, s_lead=float(s_lead),
                         speed=float(speed), r0=r0, n_coaches=n_c, train=train)
    ground = mbs.AddObject(ii.ObjectGround())
    al = geometry.alignment if hasattr(geometry, "alignment") else geometry
    ends = []
    for c in range(n_c):
        sl = s_lead - c * train.coach_spacing if c else s_lead
        w = slice(c * n_w, (c + 1) * n_w)
        ends.append(_add_coach(model, mbs, ground, al, params, sl, speed, r0, drop[w], rr[w],
                               y_off[w], sprung[c], gravity, fix_wheelsets, c))
    # couplers: between the rear end of coach c and the front end of coach c + 1
    hc = g.h_carbody
    for c in range(n_c - 1):
        b_a, p_a, A_a = ends[c]
        b_b, p_b, A_b = ends[c + 1]
        s_m = float(model.s_bodies["carbody"][c]) - 0.5 * train.coach_spacing
        P, A, _k = _frame_at(al, s_m)
        pm = P + hc * A[:, 2]
        ma = mbs.AddMarker(ii.MarkerBodyRigid(bodyNumber=b_a, localPosition=list(A_a.T @ (pm - p_a))))
        mb = mbs.AddMarker(ii.MarkerBodyRigid(bodyNumber=b_b, localPosition=list(A_b.T @ (pm - p_b))))
        k, d = float(train.coupler_stiffness), float(train.coupler_damping)
        obj = mbs.AddObject(ii.CartesianSpringDamper(markerNumbers=[ma, mb], stiffness=[k, k, k],
                                                     damping=[d, d, d]))
        model.couplers.append((obj, np.asarray(A[:, 0], float)))
    # the applied loads, one object so that an iterate's loads are one write: the generalized
    # forces of gravity on every body and of the coupling's loads on the wheelset nodes and
    # the leading car body's node (the nodes sit at the bodies' centres of mass)
    ws = list(model.nodes["wheelset"])
    cb0 = model.nodes["carbody"][0]
    model.load_nodes = ws + [cb0] + [n for n in model.gravity_forces if n not in ws and n != cb0]
    base = np.zeros(6 * len(model.load_nodes))
    for k, n in enumerate(model.load_nodes):
        base[6 * k:6 * k + 3] = model.gravity_forces[n]
    model.load_base = base
    model.load_object = mbs.AddObject(ii.ObjectGenericODE2(
        nodeNumbers=model.load_nodes, forceVector=base.tolist(),
        visualization=ii.VObjectGenericODE2(show=False)))
    return model


def _add_coach(model, mbs, ground, al, params, s_lead, speed, r0, drop, rr, y_off, so, gravity,
               fix_wheelsets, coach):
    """Add one coach (car body, bogies, wheelsets, axleboxes, suspensions) to ``mbs``.

    Returns ``(car-body body number, nominal position (3,), nominal frame (3,3))``.
    """
    g = params.geometry
    gvec = [0.0, 0.0, -float(gravity)]
    n_b = params.n_bogies
    a_pb = int(g.wheelsets_per_bogie)
    n_w = n_b * a_pb

    x_ws = np.array(params.axle_offsets())
    x_bg = np.array(params.bogie_offsets())
    x_cb = params.carbody_offset

    # ---- poses: wheelsets on the centreline; each bogie on the chord of its first and last
    # wheelsets; the car body on the chord of the first and last bogie centres (suspension
    # neutral = nominal geometry)
    s_w = s_lead + x_ws
    Pc = al.position(s_w)
    Ac = al.frame(s_w)
    kap_w = al.curvature_at(s_w)
    p_ws = Pc + (r0 - drop)[:, None] * Ac[:, :, 2]
    d_ws = y_off[:, None] * Ac[:, :, 1]

    def chord_frame(pa, na, pb, nb):
        ex = pa - pb
        ex /= np.linalg.norm(ex)
        nz = na + nb
        ez = nz - (nz @ ex) * ex
        ez /= np.linalg.norm(ez)
        return np.column_stack([ex, np.cross(ez, ex), ez])

    first = [a_pb * j for j in range(n_b)]
    last = [a_pb * j + a_pb - 1 for j in range(n_b)]
    if a_pb > 1:
        A_bg = [chord_frame(p_ws[first[j]], Ac[first[j], :, 2], p_ws[last[j]], Ac[last[j], :, 2])
                for j in range(n_b)]
    else:
        A_bg = [Ac[first[j]].copy() for j in range(n_b)]
    p_bg = [0.5 * (p_ws[first[j]] + p_ws[last[j]]) + (g.h_bogie - r0) * A_bg[j][:, 2]
            for j in range(n_b)]
    if n_b > 1:
        A_cbn = chord_frame(p_bg[0], A_bg[0][:, 2], p_bg[-1], A_bg[-1][:, 2])
    else:
        A_cbn = A_bg[0].copy()
    p_cbn = 0.5 * (p_bg[0] + p_bg[-1]) + (g.h_carbody - g.h_bogie) * A_cbn[:, 2]
    if a_pb == 2:
        kap_b = [0.5 * (kap_w[2 * j] + kap_w[2 * j + 1]) for j in range(n_b)]
    else:
        kap_b = [float(np.mean(kap_w[first[j]:last[j] + 1])) for j in range(n_b)]
    kap_cb = 0.5 * (kap_b[0] + kap_b[1]) if n_b == 2 else float(np.mean(kap_b))

    def add_body(name, props, p, A, kap, spin=0.0, s_arc=0.0):
        rv = matrix_to_rotvec(A)
        v = speed * A[:, 0]
        w_glob = speed * kap * np.array([0.0, 0.0, 1.0])
        w_loc = A.T @ w_glob + np.array([0.0, spin, 0.0])
        n = mbs.AddNode(ii.NodeRigidBodyRotVecLG(referenceCoordinates=list(p) + list(rv),
                                                 initialVelocities=list(v) + list(w_loc)))
        b = mbs.AddObject(ii.ObjectRigidBody(mass=props.mass,
                                             inertia=[props.Ixx, props.Iyy, props.Izz, 0, 0, 0],
                                             nodeNumber=n))
        model.gravity_forces[n] = [props.mass * gz for gz in gvec]   # on the load object
        model.nodes.setdefault(name, []).append(n)
        model.bodies.setdefault(name, []).append(b)
        model.s_bodies.setdefault(name, []).append(float(s_arc))
        return n, b, np.asarray(p, float), A

    so = so or {}
    dy_cb, dphi_cb = so.get("carbody", (0.0, 0.0))
    dy_bg = float(so.get("bogie", 0.0))
    ca, sa = np.cos(dphi_cb), np.sin(dphi_cb)
    Rx = np.array([[1.0, 0, 0], [0, ca, -sa], [0, sa, ca]])
    _, b_cb, p_cb, A_cb = add_body("carbody", params.carbody, p_cbn + dy_cb * A_cbn[:, 1],
                                   A_cbn @ Rx, kap_cb, s_arc=s_lead + x_cb)
    # markers are placed from the nominal poses (suspension neutral = nominal geometry)
    p_cb, A_cb = p_cbn, A_cbn
    bog = [add_body("bogie", params.bogie, p_bg[j] + dy_bg * A_bg[j][:, 1], A_bg[j], kap_b[j],
                    s_arc=s_lead + x_bg[j]) for j in range(n_b)]
    bog = [(n, b, p_bg[j], A) for j, (n, b, _p, A) in enumerate(bog)]
    # bogie centres in car-body axes (the car body sits halfway between the end bogies)
    model.bogie_x.extend(0.5 * (n_b - 1) * g.bogie_distance - j * g.bogie_distance
                         for j in range(n_b))
    model.bogie_coach.extend([coach] * n_b)

    # each wheelset: the yaw of its bogie frame (parallel axles, primary springs at rest) and
    # the roll of its own running plane (on a twisted track, a transition, the two wheelsets
    # of a bogie are rolled differently; the bogie frame's mean roll would lift one wheel)
    def wheelset_frame(i):
        ex = A_bg[i // a_pb][:, 0]
        ez = Ac[i][:, 2] - (Ac[i][:, 2] @ ex) * ex
        ez /= np.linalg.norm(ez)
        return np.column_stack([ex, np.cross(ez, ex), ez])

    wss = [add_body("wheelset", params.wheelset, p_ws[i] + d_ws[i], wheelset_frame(i), kap_w[i],
                    spin=speed / rr[i], s_arc=s_w[i]) for i in range(n_w)]
    ys = g.primary_semi_spacing
    # static loads carried by the preloaded springs on level track
    Fz_sec = (1.0 / n_b) * params.carbody.mass * gravity                 # per bogie
    Fz_prim = ((1.0 / n_b) * params.carbody.mass + params.bogie.mass) * gravity / (2.0 * a_pb)
    P = params.primary
    S = params.secondary
    for i in range(n_w):
        j = i // a_pb
        n_w_, b_w, p_w, A_w = wss[i]
        _, b_b, p_b, A_b = bog[j]
        for sg in (1.0, -1.0):
            # axlebox at the wheelset centre + sg*ys along the axle
            p_ab = p_w + sg * ys * A_w[:, 1]
            na, ba, p_a, A_a = add_body("axlebox", params.axlebox, p_ab, A_w, kap_w[i],
                                        s_arc=s_w[i])
            ref = p_ab - d_ws[i]       # nominal (unshifted) axlebox position
            ma = mbs.AddMarker(ii.MarkerBodyRigid(bodyNumber=ba, localPosition=[0.0, 0.0, 0.0]))
            mw = mbs.AddMarker(ii.MarkerBodyRigid(bodyNumber=b_w, localPosition=[0.0, sg * ys, 0.0]))
            model.joints.append(mbs.AddObject(ii.GenericJoint(
                markerNumbers=[ma, mw], constrainedAxes=[1, 1, 1, 1, 0, 1])))
            # primary: marker on the bogie frame at the axlebox point
            loc = A_b.T @ (ref - p_b)
            mb = mbs.AddMarker(ii.MarkerBodyRigid(bodyNumber=b_b, localPosition=list(loc)))
            K = np.diag([P.kx, P.ky, P.kz, 0.0, P.k_pitch, 0.0])
            C = np.diag([P.cx, P.cy, P.cz, 0.0, P.c_pitch, 0.0])
            off = [0.0, 0.0, 0.0, 0.0, 0.0, 0.0]
            off[2] = -Fz_prim / P.kz   # marker 1 (axlebox) lies below marker 0 (frame)
            model.primary.append(mbs.AddObject(ii.RigidBodySpringDamper(
                markerNumbers=[mb, ma], stiffness=K, damping=C, offset=off)))
        mwc = mbs.AddMarker(ii.MarkerBodyRigid(bodyNumber=b_w, localPosition=[0.0, 0.0, 0.0]))
        model.ws_markers.append(mwc)
        if fix_wheelsets:
            mg = mbs.AddMarker(ii.MarkerBodyRigid(bodyNumber=ground, localPosition=list(p_w)))
            mbs.AddObject(ii.GenericJoint(markerNumbers=[mg, mwc], constrainedAxes=[1] * 6))
    bs, by = g.secondary_semi_spacing, g.yaw_damper_semi_spacing
    for j in range(n_b):
        _, b_b, p_b, A_b = bog[j]
        p_s = p_b + (g.h_secondary - g.h_bogie) * A_b[:, 2]
        mb = mbs.AddMarker(ii.MarkerBodyRigid(bodyNumber=b_b, localPosition=list(A_b.T @ (p_s - p_b))))
        mc = mbs.AddMarker(ii.MarkerBodyRigid(bodyNumber=b_cb, localPosition=list(A_cb.T @ (p_s - p_cb))))
        K = np.diag([2 * S.kx, 2 * S.ky, 2 * S.kz,
                     2 * S.kz * bs ** 2 + S.k_antiroll, 0.0, 2 * S.kx * bs ** 2])
        C = np.diag([2 * S.c_yaw, S.cy, 2 * S.cz, 2 * S.cz * bs ** 2, 0.0, 2 * S.c_yaw * by ** 2])
        off = [0.0, 0.0, Fz_sec / (2 * S.kz), 0.0, 0.0, 0.0]
        model.secondary.append(mbs.AddObject(ii.RigidBodySpringDamper(
            markerNumbers=[mb, mc], stiffness=K, damping=C, offset=off)))
    return b_cb, p_cb, A_cb


def finalize_indices(model: VehicleModel) -> None:
    """After ``mbs.Assemble()``: store the ODE2 indices and reference coordinates.

    Parameters
    ----------
    model : VehicleModel, assembled
    """
    mbs = model.mbs
    model.ws_coord_index = np.array([mbs.GetNodeODE2Index(n) for n in model.nodes["wheelset"]], int)
    model.ws_ref = np.array([mbs.GetNode(n)["referenceCoordinates"] for n in model.nodes["wheelset"]],
                            float)
    n_cb = model.nodes["carbody"][0]
    model.cb_coord_index = int(mbs.GetNodeODE2Index(n_cb))
    model.cb_ref = np.array(mbs.GetNode(n_cb)["referenceCoordinates"], float)
    for k, ns in model.nodes.items():
        model.all_coord_index[k] = np.array([mbs.GetNodeODE2Index(n) for n in ns], int)
