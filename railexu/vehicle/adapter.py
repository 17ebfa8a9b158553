"""The thin Exudyn adapter of the vehicle: installs the user functions, forwards to a coupler.

:class:`ExudynVehicleAdapter` knows the Exudyn side of a built :class:`VehicleModel` and
nothing of rails, contact or recording. It installs

* ``PreNewtonResidual`` (every Newton iteration): one bulk read of ``q, q_t``, then
  ``coupler.on_iterate(adapter, t, newton_it, q, q_t)``;
* ``PostNewton`` (once per converged step): ``coupler.on_accept(adapter, t, q, q_t)``;
* ``PreStep``: the rotation-vector resets of the wheelsets (:class:`RotationVectorReset`),
  the start of the step of the contact Jacobian's connectors (if any), then
  ``coupler.keep_going`` (False stops the solver cleanly).

With a :class:`~railexu.vehicle.jacobian.ContactJacobian` the contact's stiffness and damping
enter Exudyn's iteration matrix through per-wheelset connectors whose force
:meth:`~ExudynVehicleAdapter.write_loads` cancels on every iterate (the physics is unchanged);
the predictor (Newton iterate 0) of a step is then not evaluated: its loads are the last
contact force, extrapolated linearly by the connectors.

The coupler is duck typed (``railexu.cosim.coupler.Coupler``; ``vehicle`` does not import
``cosim``). For the coupler the adapter offers the wheelset states of a coordinate vector
(``NodeRigidBodyRotVecLG``: ``x = x_ref + q[j:j+3]``, ``R = exp(theta_ref + q[j+3:j+6])``,
``v = q_t[j:j+3]``, ``omega = R q_t[j+3:j+6]``, the nodes store the body-fixed angular
velocity), :meth:`~ExudynVehicleAdapter.write_loads` (the one place where loads enter
Exudyn), and the states the recorders need.
"""
from __future__ import annotations

import math
import time

import numba
import numpy as np

import exudyn as exu

from .jacobian import connector_loads_core
from .model import VehicleModel, finalize_indices

__all__ = ["ExudynVehicleAdapter", "RotationVectorReset", "wheelset_states_core",
           "rotvec_matrix_core", "rotvec_wrap_core", "joint_error_core", "generalized_loads_core",
           "applied_loads_core", "predicted_rotations_core"]


@numba.njit(cache=True)
def rotvec_matrix_core(th, R):
    """Rotation matrix ``R = exp(skew(th))`` of a rotation vector (Rodrigues, numba).

    Parameters
    ----------
    th : ndarray (3,), rotation vector [rad]
    R : ndarray (3, 3), output
    """
    a = math.sqrt(th[0] ** 2 + th[1] ** 2 + th[2] ** 2)
    if a < 1e-12:
        s_a, c_a = 1.0, 0.5
    else:
        s_a = math.sin(a) / a
        c_a = (1.0 - math.cos(a)) / (a * a)
    K = np.zeros((3, 3))
    K[0, 1] = -th[2]
    K[0, 2] = th[1]
    K[1, 0] = th[2]
    K[1, 2] = -th[0]
    K[2, 0] = -th[1]
    K[2, 1] = th[0]
    for i in range(3):
        for j in range(3):
            kk = 0.0
            for m in range(3):
                kk += K[i, m] * K[m, j]
            R[i, j] = (1.0 if i == j else 0.0) + s_a * K[i, j] + c_a * kk


@numba.njit(cache=True)
def predicted_rotations_core(rot, omega, h, out):
    """The rotations of the wheelsets at the predictor of a step of length ``h`` (numba):
    ``out[i] = exp(h skew(omega_i)) rot[i]``, the rotation turned by ``h`` times its global
    angular velocity. Exudyn's implicit integrators predict a ``NodeRigidBodyRotVecLG``'s
    rotation so (composition with ``h`` times the body-fixed angular velocity; the tests
    compare with the predictor Exudyn computes).

    Parameters
    ----------
    rot : ndarray (m, 3, 3), rotation matrices at the start of the step (body to global)
    omega : ndarray (m, 3), global angular velocities at the start of the step [rad/s]
    h : float, step size [s]
    out : ndarray (m, 3, 3), output
    """
    th = np.empty(3)
    E = np.empty((3, 3))
    for i in range(rot.shape[0]):
        for a in range(3):
            th[a] = h * omega[i, a]
        rotvec_matrix_core(th, E)
        for a in range(3):
            for b in range(3):
                out[i, a, b] = (E[a, 0] * rot[i, 0, b] + E[a, 1] * rot[i, 1, b]
                                + E[a, 2] * rot[i, 2, b])


@numba.njit(cache=True)
def wheelset_states_core(q, qt, idx, ref, pos, rot, vel, omega):
    """Wheelset poses and twists from the ODE2 vectors (numba).

    Parameters
    ----------
    q, qt : ndarray (n,), ODE2 coordinates and velocities
    idx : ndarray (m,) int, first ODE2 index of each wheelset node
    ref : ndarray (m,6), reference coordinates (position, rotation vector)
    pos, rot, vel, omega : outputs (m,3), (m,3,3), (m,3), (m,3); omega global [rad/s]
    """
    th = np.empty(3)
    for i in range(idx.shape[0]):
        j = idx[i]
        for k in range(3):
            pos[i, k] = ref[i, k] + q[j + k]
            th[k] = ref[i, 3 + k] + q[j + 3 + k]
            vel[i, k] = qt[j + k]
        rotvec_matrix_core(th, rot[i])
        for k in range(3):
            omega[i, k] = (rot[i, k, 0] * qt[j + 3] + rot[i, k, 1] * qt[j + 4]
                           + rot[i, k, 2] * qt[j + 5])


@numba.njit(cache=True)
def generalized_loads_core(base, F, corr, drive, rot, out, torque):
    """The applied loads of one iterate (numba): the load object's generalized forces ``out``,
    ``base`` (gravity) plus the wheelset forces and torques on its first ``m`` nodes and the
    drive on node ``m``, and the wheelset torques.

    On a ``NodeRigidBodyRotVecLG`` (velocity coordinates: the global velocity of the centre
    and the body-fixed angular velocity), a global force ``f`` at the centre is the generalized
    force on the displacement coordinates and a global torque ``tau`` the generalized force
    ``R^T tau`` on the rotation coordinates (``R`` the node's rotation at the iterate: what
    Exudyn's ``LoadTorqueVector`` applies, which the tests check).

    Parameters
    ----------
    base : ndarray (6 k,), the generalized forces of gravity on the load object's ``k >= m + 1``
        nodes [N]
    F : ndarray (m, >= 6), global force [N] and torque [N m] on each wheelset centre
    corr : ndarray (m, 6), added to ``F[:, 0:6]`` (the contact Jacobian's cancellation; zeros
        without)
    drive : ndarray (3,), global force on the leading car body's centre [N]
    rot : ndarray (m, 3, 3), rotation matrices of the wheelsets at the iterate (body to global)
    out : ndarray (6 k,), output: the load object's ``forceVector`` [N, N m]
    torque : ndarray (m, 3), output: global torque on each wheelset [N m]
    """
    for j in range(out.shape[0]):
        out[j] = base[j]
    m = F.shape[0]
    for i in range(m):
        for a in range(3):
            out[6 * i + a] += F[i, a] + corr[i, a]
            torque[i, a] = F[i, 3 + a] + corr[i, 3 + a]
        for a in range(3):
            out[6 * i + 3 + a] += (rot[i, 0, a] * torque[i, 0] + rot[i, 1, a] * torque[i, 1]
                                   + rot[i, 2, a] * torque[i, 2])
    for a in range(3):
        out[6 * m + a] += drive[a]


@numba.njit(cache=True)
def applied_loads_core(base, F, drive, out, torque, A, K, D, off, pos, rot, vel, omega, corr):
    """The applied loads of one iterate with the contact Jacobian's connectors in one call
    (numba): ``corr``, the forces that cancel the connectors at the wheelset states
    (:func:`railexu.vehicle.jacobian.connector_loads_core` of ``A, K, D, off, pos, vel,
    omega``), then :func:`generalized_loads_core` of ``base, F, corr, drive, rot``.

    Parameters
    ----------
    base, F, drive, out, torque : as :func:`generalized_loads_core` [N, N m]
    A, K, D, off, pos, vel, omega : as :func:`railexu.vehicle.jacobian.connector_loads_core`
    rot : ndarray (m, 3, 3), rotation matrices of the wheelsets (:func:`generalized_loads_core`)
    corr : ndarray (m, 6), output: the cancelling force and torque [N, N m]
    """
    connector_loads_core(A, K, D, off, pos, vel, omega, corr)
    generalized_loads_core(base, F, corr, drive, rot, out, torque)


@numba.njit(cache=True)
def rotvec_wrap_core(q, idx, ref):
    """``theta' = theta (1 - 2 pi / |theta|)`` in ``q`` (in place) for every wheelset node whose
    total rotation vector ``theta = ref[i, 3:6] + q[idx[i] + 3: idx[i] + 6]`` has
    ``|theta| > pi`` (numba); returns the number of nodes changed.

    Parameters
    ----------
    q : ndarray (n,), ODE2 coordinates (modified)
    idx : ndarray (m,) int64, first ODE2 index of each wheelset node
    ref : ndarray (m, 6), reference coordinates (position, rotation vector [rad])
    """
    n_changed = 0
    for i in range(idx.shape[0]):
        j = idx[i]
        a = math.sqrt((ref[i, 3] + q[j + 3]) ** 2 + (ref[i, 4] + q[j + 4]) ** 2
                      + (ref[i, 5] + q[j + 5]) ** 2)
        if a > math.pi:
            f = 1.0 - 2.0 * math.pi / a
            for k in range(3):
                q[j + 3 + k] = (ref[i, 3 + k] + q[j + 3 + k]) * f - ref[i, 3 + k]
            n_changed += 1
    return n_changed


@numba.njit(cache=True)
def joint_error_core(q, ab_idx, ab_ref, ab_ws, ab_arm, ws_pos, ws_rot):
    """Largest component of ``x_axlebox - (x_ws + arm e_y)`` over the axleboxes [m] (numba);
    0 without axleboxes.

    Parameters
    ----------
    q : ndarray (n,), ODE2 coordinates [m, rad]
    ab_idx : ndarray (m,) int64, first ODE2 index of each axlebox node
    ab_ref : ndarray (m, 3), reference positions of the axlebox nodes [m]
    ab_ws : ndarray (m,) int64, wheelset of each axlebox
    ab_arm : ndarray (m,), position of each axlebox along its wheelset's axle ``e_y`` [m]
    ws_pos : ndarray (n_ws, 3), wheelset centres [m]
    ws_rot : ndarray (n_ws, 3, 3), wheelset rotation matrices (``e_y`` = column 1)
    """
    err = 0.0
    for a in range(ab_idx.shape[0]):
        i = ab_ws[a]
        j = ab_idx[a]
        for k in range(3):
            d = abs(ab_ref[a, k] + q[j + k] - (ws_pos[i, k] + ab_arm[a] * ws_rot[i, k, 1]))
            if d > err:
                err = d
    return err


class RotationVectorReset:
    """Keeps the wheelset rotation vectors away from ``|theta| = 2 pi``, where the
    rotation-vector tangent operator is singular: ``theta' = theta (1 - 2 pi / |theta|)`` is
    the same rotation (applied before a step when ``|theta| > pi``).

    Parameters
    ----------
    idx : ndarray (m,) int, first ODE2 index of each wheelset node
    ref : ndarray (m, 6), reference coordinates of the wheelset nodes

    Attributes
    ----------
    n_resets : int, steps at which a reset was made
    """

    def __init__(self, idx, ref):
        self.idx = idx
        self.ref = ref
        self.n_resets = 0

    def __call__(self, sd) -> np.ndarray:
        """Reset the rotation vectors in the system data ``sd`` where needed; returns the
        (current) ODE2 coordinates after the reset."""
        q = sd.GetODE2Coordinates()
        if rotvec_wrap_core(q, self.idx, self.ref) == 0:
            return q
        sd.SetODE2Coordinates(q, configuration=exu.ConfigurationType.Current)
        sd.SetODE2Coordinates(q, configuration=exu.ConfigurationType.StartOfStep)
        self.n_resets += 1
        return q


class ExudynVehicleAdapter:
    """Exudyn user functions of a vehicle, forwarding to a coupler (module docstring).

    Parameters
    ----------
    model : VehicleModel, built and assembled
    coupler : object with ``on_iterate``, ``on_accept``, ``keep_going``, ``evaluate`` and
        ``s_ws`` (:class:`railexu.cosim.coupler.Coupler`)
    jacobian : ContactJacobian or None, the contact's stiffness in the Newton Jacobian (its
        connectors added to the model before ``Assemble``)

    Attributes
    ----------
    callback_time : float, wall time spent in the user functions [s]
    """

    def __init__(self, model: VehicleModel, coupler, jacobian=None):
        self.model = model
        self.coupler = coupler
        self.jacobian = jacobian
        self.callback_time = 0.0
        self._F = None
        self._drive = None

    # ------------------------------------------------------------------ set-up
    def install(self) -> None:
        """Read the indices, register the user functions on the (assembled) MainSystem and
        write the loads of the initial state (initial accelerations of GeneralizedAlpha)."""
        finalize_indices(self.model)
        m = self.model
        self.idx = m.ws_coord_index.astype(np.int64)
        self.ref = np.ascontiguousarray(m.ws_ref)
        n = self.idx.shape[0]
        self.ws_pos = np.zeros((n, 3))
        self.ws_rot = np.zeros((n, 3, 3))
        self.ws_vel = np.zeros((n, 3))
        self.ws_omega = np.zeros((n, 3))
        #: the arguments of :func:`wheelset_states_core` after ``q, qt``: a coupler may compute
        #: the wheelset states in its own compiled call (:mod:`railexu.cosim.fused`)
        self.state_args = (self.idx, self.ref, self.ws_pos, self.ws_rot, self.ws_vel,
                           self.ws_omega)
        self.cb_idx = np.asarray(m.all_coord_index["carbody"], np.int64)
        self._cb_j6 = self.cb_idx[:, None] + np.arange(6)[None, :]
        self._cb_j3 = np.ascontiguousarray(self._cb_j6[:, 3:6])
        self._spin_idx = self.idx + 4
        self._accepted = None   # (q, q_t) of the step being accepted, during PostNewton
        self.cb_ref = np.array([m.mbs.GetNode(nd)["referenceCoordinates"]
                                for nd in m.nodes["carbody"]], float)
        #: ``(j, p_ref)``: the leading car body's first coordinate in ``q`` and its reference
        #: position [m] (:meth:`carbody_translation` of coach 0 is ``p_ref + q[j:j+3]``)
        self.carbody_args = (int(self.cb_idx[0]), np.ascontiguousarray(self.cb_ref[0, :3]))
        self._ab_idx = m.all_coord_index["axlebox"].astype(np.int64)
        self._ab_ref = np.array([m.mbs.GetNode(nd)["referenceCoordinates"]
                                 for nd in m.nodes["axlebox"]], float)
        self._ab_y = m.params.geometry.primary_semi_spacing
        # axlebox a sits on wheelset a // 2, left (+) for even a, at +-primary_semi_spacing
        na = self._ab_idx.shape[0]
        self._ab_ref3 = np.ascontiguousarray(self._ab_ref[:, :3]) if na else np.zeros((0, 3))
        self._ab_ws = np.arange(na) // 2
        self._ab_arm = np.where(np.arange(na) % 2 == 0, 1.0, -1.0) * self._ab_y
        self.rotvec_reset = RotationVectorReset(self.idx, self.ref)
        mbs = m.mbs
        self._sd = mbs.systemData
        self._set = mbs.SetObjectParameter
        self._gen = np.zeros(6 * len(m.load_nodes))
        self._torque = np.zeros((n, 3))
        self._rot_pred = np.zeros((n, 3, 3))
        self._no_corr = np.zeros((n, 6))
        self._no_drive = np.zeros(3)
        jac = self.jacobian
        self._F_keep = np.zeros((n, 6))
        #: with a contact Jacobian, the arguments of :func:`applied_loads_core` after ``F`` and
        #: ``drive``, and the array of the loads kept for the next PreStep: a coupler may
        #: compute the applied loads in its own compiled call and then write them with
        #: :meth:`write_applied` (:mod:`railexu.cosim.fused`); None without
        self.load_args = (None if jac is None else
                          (m.load_base, self._gen, self._torque, jac.A, jac.K, jac.D, jac.off,
                           jac.correction_array, self._F_keep))
        mbs.SetPreNewtonResidualUserFunction(self._pre_newton)
        mbs.SetPostNewtonUserFunction(self._post_newton)
        mbs.SetPreStepUserFunction(self._pre_step)
        self.coupler.evaluate(self, self._sd.GetODE2Coordinates(),
                              self._sd.GetODE2Coordinates_t(), 0.0)

    # ------------------------------------------------------------------ user functions
    def _pre_newton(self, mbs, t, newtonIt, discontinuousIt):
        if newtonIt == 0 and self.jacobian is not None and self.jacobian.skip_predictor:
            return  # the predictor: the last contact force, extrapolated by the connectors
        t0 = time.perf_counter()
        q = self._sd.GetODE2Coordinates()
        qt = self._sd.GetODE2Coordinates_t()
        self.coupler.on_iterate(self, t, newtonIt, q, qt)
        self.callback_time += time.perf_counter() - t0

    def _post_newton(self, mbs, t):
        t0 = time.perf_counter()
        q = self._sd.GetODE2Coordinates()
        qt = self._sd.GetODE2Coordinates_t()
        self._accepted = (q, qt)    # the recorders' reads of the accepted state
        try:
            self.coupler.on_accept(self, t, q, qt)
        finally:
            self._accepted = None
        self.callback_time += time.perf_counter() - t0
        return [0.0, -1.0]

    def _pre_step(self, mbs, t):
        q = self.rotvec_reset(self._sd)
        if self.jacobian is not None and self._F is not None:
            t0 = time.perf_counter()
            self.wheelset_states(q, self._sd.GetODE2Coordinates_t())
            self.jacobian.start_step(self.ws_pos, self.ws_rot, self.coupler.s_ws)
            # the last contact force, new offsets, the torques at the predictor's rotations
            # (a coupler without a step size: at the step's start)
            h = getattr(self.coupler, "dt", None)
            rot = None
            if h is not None:
                predicted_rotations_core(self.ws_rot, self.ws_omega, h, self._rot_pred)
                rot = self._rot_pred
            self.write_loads(self._F, self._drive, rot=rot)
            self.callback_time += time.perf_counter() - t0
        return self.coupler.keep_going

    # ------------------------------------------------------------------ for the coupler
    @property
    def contact_linearized(self) -> bool:
        """True when the Newton Jacobian carries the contact's stiffness and damping (the
        connectors of the contact Jacobian): a Newton iterate without a new contact evaluation
        then sees the contact's linearisation about the last evaluated iterate."""
        return self.jacobian is not None

    def wheelset_states(self, q, qt):
        """``(pos (m,3) [m], rot (m,3,3), vel (m,3) [m/s], omega (m,3) [rad/s])`` of the
        wheelsets at the coordinates ``q`` and velocities ``qt`` (working arrays)."""
        wheelset_states_core(q, qt, self.idx, self.ref, self.ws_pos, self.ws_rot, self.ws_vel,
                             self.ws_omega)
        return self.ws_pos, self.ws_rot, self.ws_vel, self.ws_omega

    def carbody_translation(self, q, qt, coach: int = 0):
        """``(position (3,) [m], velocity (3,) [m/s])`` of a car body's centre of mass."""
        j = self.cb_idx[coach]
        return self.cb_ref[coach, :3] + q[j:j + 3], qt[j:j + 3]

    def write_loads(self, F: np.ndarray, drive=None, rot=None) -> None:
        """Write the wheelset loads and the drive force into the Exudyn model: one write of the
        load object's generalized forces (:func:`generalized_loads_core`).

        With a contact Jacobian, the connectors' force at the wheelset states of that call is
        cancelled here.

        Parameters
        ----------
        F : ndarray (m, >= 6), global force [N] and torque [N m] on each wheelset centre
            (columns 0:3, 3:6)
        drive : ndarray (3,) or None, global drive force on the leading car body [N]
        rot : ndarray (m, 3, 3) or None, the wheelsets' rotations at the iterate the loads act
            on, for the torques' generalized forces (None: those of the last
            :meth:`wheelset_states`, the iterate evaluated)
        """
        m = self.model
        jac = self.jacobian
        rot = self.ws_rot if rot is None else rot
        if jac is not None:
            self._F, self._drive = F[:, 0:6].copy(), drive
            applied_loads_core(m.load_base, F, self._no_drive if drive is None else drive,
                               self._gen, self._torque, jac.A, jac.K, jac.D, jac.off,
                               self.ws_pos, rot, self.ws_vel, self.ws_omega,
                               jac.correction_array)
        else:
            generalized_loads_core(m.load_base, F, self._no_corr,
                                   self._no_drive if drive is None else drive, rot,
                                   self._gen, self._torque)
        self._write_exudyn()

    def write_applied(self, drive=None) -> None:
        """Write the applied loads that a coupler's compiled call computed into the arrays of
        :attr:`load_args` (:func:`applied_loads_core` at the wheelset states of that call,
        the wheelset loads kept in its last array) into the Exudyn model, as
        :meth:`write_loads` does after computing them.

        Parameters
        ----------
        drive : ndarray (3,) or None, the drive force of that call [N] (kept for PreStep)
        """
        self._F, self._drive = self._F_keep, drive
        self._write_exudyn()

    def _write_exudyn(self) -> None:
        # one write: the load object's generalized forces hold the forces and the torques
        self._set(self.model.load_object, "forceVector", self._gen)

    def set_contact_jacobian(self, K_global, D_global) -> None:
        """The contact's Jacobian for the connectors of the contact Jacobian
        (:meth:`railexu.vehicle.jacobian.ContactJacobian.set_jacobian`)."""
        self.jacobian.set_jacobian(K_global, D_global)

    def perturbed_states(self, q, qt, kind: str, axis: int, h: float):
        """Copies of ``(q, qt)`` with every wheelset moved by ``h`` along the global ``axis``
        (0, 1, 2): ``kind = "x"`` its centre [m], ``"v"`` its velocity [m/s], ``"w"`` its
        angular velocity [rad/s] (the nodes store the body-fixed one, ``R^T omega``; ``R`` of
        the last :meth:`wheelset_states` call). For finite differences of the contact."""
        q = np.array(q, float)
        qt = np.array(qt, float)
        if kind == "x":
            q[self.idx + axis] += h
        elif kind == "v":
            qt[self.idx + axis] += h
        elif kind == "w":
            for i, j in enumerate(self.idx):
                qt[j + 3:j + 6] += h * self.ws_rot[i][axis, :]
        else:
            raise ValueError(f"kind = {kind!r} is invalid: must be 'x', 'v' or 'w'")
        return q, qt

    def spin(self, qt) -> np.ndarray:
        """Body-fixed spin rates of the wheelsets (m,) [rad/s]."""
        return qt[self._spin_idx]

    # ------------------------------------------------------------------ for the recorders
    def carbody_states(self):
        """``(cb_ref (c,6), q (c,6), omega_body (c,3), qtt (c,6))`` of the car bodies."""
        sd = self._sd
        q, qt = self._accepted if self._accepted is not None else (sd.GetODE2Coordinates(),
                                                                   sd.GetODE2Coordinates_t())
        qtt = sd.GetODE2Coordinates_tt()
        j6 = self._cb_j6
        return self.cb_ref, q[j6], qt[self._cb_j3], qtt[j6]

    def bogie_points(self):
        """``(x (b,) [m], car body (b,) int)``: the longitudinal position of each bogie centre
        in its car body's axes and the car body it carries (leading first)."""
        m = self.model
        return np.asarray(m.bogie_x, float), np.asarray(m.bogie_coach, np.int64)

    def constraint_error(self, ws_pos, ws_rot) -> float:
        """Largest position error of the wheelset-axlebox joints [m] (from the node states)."""
        q = self._accepted[0] if self._accepted is not None else self._sd.GetODE2Coordinates()
        return joint_error_core(q, self._ab_idx, self._ab_ref3, self._ab_ws, self._ab_arm,
                                ws_pos, ws_rot)

    def coupler_forces(self) -> np.ndarray:
        """Tension of the couplers between coaches (n_coaches - 1,) [N], + pulling."""
        m = self.model
        if not m.couplers:
            return np.zeros(0)
        out = np.empty(len(m.couplers))
        for c, (obj, ex) in enumerate(m.couplers):
            f = np.asarray(m.mbs.GetObjectOutput(obj, exu.OutputVariableType.Force), float)
            out[c] = -float(f @ ex)   # Exudyn: force on marker 1 (rear coach) along +ex when compressed
        return out

    def body_poses(self):
        """``(names, position (b,3) [m], rotation vector (b,3) [rad])`` of all bodies now."""
        m = self.model
        if not hasattr(self, "_body_idx"):
            names, idx, ref = [], [], []
            for name, nd in m.body_names():
                names.append(name)
                idx.append(int(m.mbs.GetNodeODE2Index(nd)))
                ref.append(np.asarray(m.mbs.GetNode(nd)["referenceCoordinates"], float))
            self._body_names = names
            self._body_idx = np.array(idx, np.int64)[:, None] + np.arange(6)[None, :]
            self._body_ref = np.array(ref, float)
        q = np.asarray(self._sd.GetODE2Coordinates())
        c = self._body_ref + q[self._body_idx]
        return self._body_names, c[:, :3], c[:, 3:]
