"""The contact's stiffness and damping in Exudyn's Newton Jacobian, without changing the physics.

The wheel-rail contact enters the Exudyn model as applied loads (forces and torques as the
generalized forces of the vehicle's load object, written from the ``PreNewtonResidual`` user
function), so Exudyn's Newton iteration does not see its stiffness: the iteration matrix
holds the inertia and the suspension only, and the stiff contact (about 1e9 N/m per wheel
normal to the rail, creep forces acting like dampers ``c ~ f / V``) makes the iteration
contract slowly.

:class:`ContactJacobian` adds, per wheelset, an ``ObjectConnectorRigidBodySpringDamper``
between a ground marker and the wheelset centre, with stiffness ``K`` and damping ``D`` that
approximate the contact's (measured from the contact by finite differences, see
:meth:`railexu.cosim.coupler.Coupler.contact_jacobian`), and the vehicle adapter adds the
force this connector produces back to the applied contact load on every Newton iterate,
computed from the same coordinates (:meth:`ContactJacobian.correction`):

    F_load = F_contact + F_cancel,   F_cancel = -(force of the connector on the wheelset)

so the residual is the contact's alone (the physics is unchanged to round-off) while the
iteration matrix gains ``K + D gamma / (beta h)``. The connectors' translational offsets are
reset to the wheelset positions every ``reset_distance`` of travel (default 0.1 m, about 16
steps of the paper's case), so their spring forces stay small and no digits are lost in the
cancellation.

Exudyn's connector law (``ObjectConnectorRigidBodySpringDamper``, Exudyn theory manual): with
the joint frame ``A`` of marker 0 (here the track frame ``[t, l, n]`` at the wheelset, marker 0
on the ground), the relative displacement ``u = A^T (p1 - p0) - offset[:3]``, the relative
velocity ``A^T (v1 - v0)`` and angular velocity ``A^T (omega1 - omega0)`` give
``[f; m] = K [u; angles] + D [A^T v; A^T omega]`` in joint coordinates, acting on marker 1 as
``-A f``, ``-A m``. The rotational stiffness is left zero (the relative angles are Tait-Bryan
angles, singular for the spinning wheelset; marker 1's frame is reset with the offsets, so
that they start from zero and stay below ``reset_distance / r0``, 0.22 rad for 0.1 m and a
rolling radius of 0.46 m, far from the singularity at pi/2). With zero rotational stiffness
and the non-intrinsic formulation (Exudyn's default) neither the force nor the Jacobian
depends on marker 1's frame or on the offsets: the resets only keep the cancelled forces
small. Resetting at every step instead (8 ``SetObjectParameter`` calls) cost about 55 us per
step on the paper's C1 case.
"""
from __future__ import annotations

import numba
import numpy as np

from exudyn import itemInterface as ii

from .._validate import ParameterError, check_positive

__all__ = ["ContactJacobian", "connector_loads_core"]


@numba.njit(cache=True)
def connector_loads_core(A, K, D, off, pos, vel, omega, out):
    """Force and torque of the connectors on the wheelsets, with the sign reversed (numba).

    Parameters
    ----------
    A : ndarray (n, 3, 3), joint frames (columns, global)
    K : ndarray (n, 6, 6), stiffness in joint coordinates [N/m] (rotational columns unused)
    D : ndarray (n, 6, 6), damping in joint coordinates [N s/m, N m s/rad]
    off : ndarray (n, 3), translational offsets in joint coordinates [m]
    pos, vel, omega : ndarray (n, 3), wheelset centres [m], velocities [m/s], angular
        velocities [rad/s], global
    out : ndarray (n, 6), output ``[A f, A m]`` [N, N m]: what cancels the connectors' force
        and torque on the wheelsets
    """
    u = np.empty(6)
    f = np.empty(3)
    for i in range(A.shape[0]):
        for k in range(3):
            a = 0.0
            b = 0.0
            c = 0.0
            for m in range(3):
                a += A[i, m, k] * pos[i, m]
                b += A[i, m, k] * vel[i, m]
                c += A[i, m, k] * omega[i, m]
            u[k] = b
            u[3 + k] = c
            f[k] = a - off[i, k]
        for r in range(6):
            acc = 0.0
            for k in range(3):
                acc += K[i, r, k] * f[k]
            for k in range(6):
                acc += D[i, r, k] * u[k]
            out[i, r] = acc
        for r in range(2):
            f0 = out[i, 3 * r]
            f1 = out[i, 3 * r + 1]
            f2 = out[i, 3 * r + 2]
            for m in range(3):
                out[i, 3 * r + m] = A[i, m, 0] * f0 + A[i, m, 1] * f1 + A[i, m, 2] * f2


def _twice(R: np.ndarray) -> np.ndarray:
    """``diag(R, R)`` (6, 6) of a 3x3 matrix: the rotation of a force-torque (or velocity and
    angular velocity) pair (scipy's ``block_diag`` costs about 100 us a call)."""
    T = np.zeros((6, 6))
    T[:3, :3] = R
    T[3:, 3:] = R
    return T


class ContactJacobian:
    """Per-wheelset rigid-body spring-dampers whose force the adapter removes from the loads.

    Create it on the built model **before** ``mbs.Assemble()`` (it adds a ground object, a
    ground marker and one connector per wheelset); the stiffness and damping are zero until
    :meth:`set_jacobian`. The :class:`~railexu.vehicle.adapter.ExudynVehicleAdapter` calls
    :meth:`start_step` at every ``PreStep`` and adds :meth:`correction` to the wheelset loads
    it writes.

    Parameters
    ----------
    model : VehicleModel, built, not yet assembled
    alignment : Alignment, the track's centreline (the connectors' frames follow its track
        frames at the wheelsets)
    frame_update : float, distance travelled by the leading wheelset between updates of the
        connectors' frames [m]
    skip_predictor : bool, no contact evaluation on the predictor (Newton iterate 0) of a
        step: its loads are the last contact force, extrapolated linearly by the connectors
    reset_distance : float, distance travelled by the leading wheelset between resets of the
        connectors' offsets and marker-1 frames [m] (module docstring)

    Attributes
    ----------
    objects : list of int, the connector objects
    K, D : ndarray (n, 6, 6), stiffness and damping in joint coordinates
    n_frame_updates : int
    n_resets : int, resets of the offsets and marker-1 frames (:meth:`start_step`)
    """

    def __init__(self, model, alignment, frame_update: float = 1.0, skip_predictor: bool = True,
                 reset_distance: float = 0.1):
        check_positive("frame_update", frame_update, "m")
        check_positive("reset_distance", reset_distance, "m")
        self.reset_distance = float(reset_distance)
        self._s_reset = None
        self.n_resets = 0
        mbs = model.mbs
        n = len(model.ws_markers)
        self.mbs = mbs
        self.alignment = alignment
        self.frame_update = float(frame_update)
        self.skip_predictor = bool(skip_predictor)
        s_ws = np.asarray(model.s_bodies["wheelset"], float)
        self.A = np.ascontiguousarray(alignment.frame(s_ws), float)
        self._s_frame = float(s_ws[0])
        self.K = np.zeros((n, 6, 6))
        self.D = np.zeros((n, 6, 6))
        self.off = np.zeros((n, 3))
        ground = mbs.AddObject(ii.ObjectGround())
        mg = mbs.AddMarker(ii.MarkerBodyRigid(bodyNumber=ground, localPosition=[0.0, 0.0, 0.0]))
        self.objects = []
        for i in range(n):
            mw = model.ws_markers[i]
            p = np.asarray(mbs.GetNode(model.nodes["wheelset"][i])["referenceCoordinates"][:3], float)
            self.off[i] = self.A[i].T @ p
            self.objects.append(mbs.AddObject(ii.ObjectConnectorRigidBodySpringDamper(
                markerNumbers=[mg, mw], stiffness=np.zeros((6, 6)).tolist(),
                damping=np.zeros((6, 6)).tolist(), rotationMarker0=self.A[i].tolist(),
                offset=[*self.off[i].tolist(), 0.0, 0.0, 0.0],
                visualization=ii.VRigidBodySpringDamper(show=False))))
        self.n_frame_updates = 0
        self._corr = np.zeros((n, 6))

    @property
    def n_wheelsets(self) -> int:
        """Number of connectors (wheelsets)."""
        return len(self.objects)

    def set_jacobian(self, K_global, D_global) -> None:
        """Set the connectors' stiffness and damping from the contact's Jacobian in global
        components.

        Parameters
        ----------
        K_global : ndarray (n, 3, 3), ``-dF/dx`` of each wheelset's contact force with respect
            to its centre's position [N/m]
        D_global : ndarray (n, 6, 6), ``-d[F, M]/d[v, omega]`` with respect to its velocity and
            angular velocity [N s/m, N s, N m s/rad]
        """
        K_global = np.asarray(K_global, float)
        D_global = np.asarray(D_global, float)
        n = self.n_wheelsets
        if K_global.shape != (n, 3, 3) or D_global.shape != (n, 6, 6):
            raise ParameterError(f"K_global, D_global have shapes {K_global.shape}, {D_global.shape}: "
                                 f"need ({n}, 3, 3), ({n}, 6, 6)")
        st = self.mbs.SetObjectParameter
        for i, o in enumerate(self.objects):
            A = self.A[i]
            T = _twice(A)
            self.K[i] = 0.0
            self.K[i, :3, :3] = A.T @ K_global[i] @ A
            self.D[i] = T.T @ D_global[i] @ T
            st(o, "stiffness", self.K[i].tolist())
            st(o, "damping", self.D[i].tolist())

    def start_step(self, ws_pos, ws_rot, s_ws) -> None:
        """Start of a step: once the leading wheelset has moved ``frame_update`` metres, the
        joint frames to the track frames at the wheelsets (:meth:`set_frames`); then, and once
        it has moved ``reset_distance`` since the last reset, the connectors' offsets to the
        wheelset positions (their spring forces start from zero) and marker 1's frames (the
        relative rotation starts from zero).

        Parameters
        ----------
        ws_pos : ndarray (n, 3), wheelset centres [m]
        ws_rot : ndarray (n, 3, 3), wheelset rotation matrices
        s_ws : ndarray (n,), arc lengths of the wheelsets [m]
        """
        st = self.mbs.SetObjectParameter
        s0 = float(s_ws[0])
        if abs(s0 - self._s_frame) > self.frame_update:
            self.set_frames(s_ws)
            self._s_reset = None
        if self._s_reset is not None and abs(s0 - self._s_reset) <= self.reset_distance:
            return
        self._s_reset = s0
        self.n_resets += 1
        for i, o in enumerate(self.objects):
            d = self.A[i].T @ ws_pos[i]
            self.off[i] = d
            st(o, "offset", [float(d[0]), float(d[1]), float(d[2]), 0.0, 0.0, 0.0])
            st(o, "rotationMarker1", (ws_rot[i].T @ self.A[i]).tolist())

    def set_frames(self, s_ws) -> None:
        """Joint frames to the track frames at the arc lengths ``s_ws (n,)`` [m]; the stiffness
        and damping keep their global values (rotated with the frames)."""
        A_new = np.ascontiguousarray(self.alignment.frame(np.asarray(s_ws, float)), float)
        st = self.mbs.SetObjectParameter
        for i, o in enumerate(self.objects):
            R = A_new[i].T @ self.A[i]        # old joint coordinates -> new
            T = _twice(R)
            self.K[i] = T @ self.K[i] @ T.T
            self.D[i] = T @ self.D[i] @ T.T
            st(o, "rotationMarker0", A_new[i].tolist())
            st(o, "stiffness", self.K[i].tolist())
            st(o, "damping", self.D[i].tolist())
        self.A[...] = A_new   # in place: the applied loads' compiled call holds the array
        self._s_frame = float(np.asarray(s_ws, float)[0])
        self.n_frame_updates += 1

    @property
    def correction_array(self) -> np.ndarray:
        """The array :meth:`correction` fills and returns, ``(n, 6)`` [N, N m]."""
        return self._corr

    def correction(self, ws_pos, ws_vel, ws_omega) -> np.ndarray:
        """Force and torque ``(n, 6)`` [N, N m] to ADD to the wheelset loads so that the
        connectors' forces at the wheelset states ``ws_pos, ws_vel, ws_omega (n, 3)`` (global;
        those of the iterate the loads are written for) cancel (:func:`connector_loads_core`).
        """
        connector_loads_core(self.A, self.K, self.D, self.off, ws_pos, ws_vel, ws_omega,
                             self._corr)
        return self._corr
