"""The vehicle's load object: applied forces and torques as the generalized forces of one
``ObjectGenericODE2`` (railexu.vehicle.model, railexu.vehicle.adapter) against Exudyn's own
``LoadForceVector``, ``LoadTorqueVector`` and ``LoadMassProportional`` on a spinning,
translating rigid body."""
from __future__ import annotations

import numpy as np

import exudyn as exu
import exudyn.itemInterface as ii

from railexu.vehicle.adapter import (generalized_loads_core, predicted_rotations_core,
                                     rotvec_matrix_core)


#: reference coordinates of the spinning body: position [m], rotation vector [rad]
REF = [0.0, 0.0, 0.0, 0.1, 0.2, 0.3]


def _spinning_body():
    """A wheelset-like body at 30 m/s, spinning at 70 rad/s and tumbling: ``(mbs, SC, node,
    body, centre marker)``."""
    SC = exu.SystemContainer()
    mbs = SC.AddSystem()
    n = mbs.AddNode(ii.NodeRigidBodyRotVecLG(referenceCoordinates=REF,
                                             initialVelocities=[30.0, 0, 0, 0.5, 70.0, 0.2]))
    b = mbs.AddObject(ii.ObjectRigidBody(mass=1800.0, inertia=[900, 120, 900, 0, 0, 0],
                                         nodeNumber=n))
    m = mbs.AddMarker(ii.MarkerBodyRigid(bodyNumber=b, localPosition=[0, 0, 0]))
    return mbs, SC, n, b, m


def _solve(mbs, n_steps: int = 200, h: float = 2e-4, tight: bool = True):
    """Assemble and integrate ``n_steps`` GeneralizedAlpha steps of ``h`` [s]; returns the
    coordinates and velocities at the end."""
    mbs.Assemble()
    s = exu.SimulationSettings()
    s.timeIntegration.numberOfSteps = n_steps
    s.timeIntegration.endTime = n_steps * h
    s.timeIntegration.verboseMode = 0
    s.solution.file.write = False
    if tight:
        s.timeIntegration.newton.relativeTolerance = 1e-12
        s.timeIntegration.newton.absoluteTolerance = 1e-12
    mbs.SolveDynamic(s, solverType=exu.DynamicSolverType.GeneralizedAlpha)
    return (np.array(mbs.systemData.GetODE2Coordinates()),
            np.array(mbs.systemData.GetODE2Coordinates_t()))


def _run(generic: bool):
    mbs, SC, n, b, m = _spinning_body()
    F = np.array([[1.2e3, -4e4, 9e4, 0.0, 0.0, 0.0]])
    g = [0.0, 0.0, -9.81]
    if generic:
        base = np.zeros(12)
        base[0:3] = 1800.0 * np.array(g)
        out = np.zeros(12)
        generalized_loads_core(base, F, np.zeros((1, 6)), np.array([5.0, 6.0, 7.0]),
                               np.eye(3)[None], out, np.zeros((1, 3)))
        n2 = mbs.AddNode(ii.NodeRigidBodyRotVecLG(referenceCoordinates=[5, 0, 0, 0, 0, 0]))
        mbs.AddObject(ii.ObjectRigidBody(mass=10.0, inertia=[1, 1, 1, 0, 0, 0], nodeNumber=n2))
        mbs.AddObject(ii.ObjectGenericODE2(nodeNumbers=[n, n2], forceVector=out.tolist()))
    else:
        mm = mbs.AddMarker(ii.MarkerBodyMass(bodyNumber=b))
        mbs.AddLoad(ii.LoadMassProportional(markerNumber=mm, loadVector=g))
        mbs.AddLoad(ii.LoadForceVector(markerNumber=m, loadVector=F[0, :3].tolist()))
        n2 = mbs.AddNode(ii.NodeRigidBodyRotVecLG(referenceCoordinates=[5, 0, 0, 0, 0, 0]))
        b2 = mbs.AddObject(ii.ObjectRigidBody(mass=10.0, inertia=[1, 1, 1, 0, 0, 0],
                                              nodeNumber=n2))
        m2 = mbs.AddMarker(ii.MarkerBodyRigid(bodyNumber=b2, localPosition=[0, 0, 0]))
        mbs.AddLoad(ii.LoadForceVector(markerNumber=m2, loadVector=[5.0, 6.0, 7.0]))
    return _solve(mbs)[0]


def test_load_object_equals_exudyn_loads():
    """Gravity, a wheelset force and the drive through the load object move the bodies as
    Exudyn's loads do (spin 70 rad/s: the generalized force of a global force at the node is
    the force on its displacement coordinates, whatever the rotation)."""
    a, b = _run(False), _run(True)
    assert abs(a[2] - (-0.5 * 9.81 * 0.04 ** 2 + 0.5 * 9e4 / 1800.0 * 0.04 ** 2)) < 1e-9
    np.testing.assert_allclose(b, a, rtol=0, atol=1e-12)


def _run_torque(generic: bool, tau, corr):
    """The spinning body under a global torque: by Exudyn's ``LoadTorqueVector`` or by the
    load object, whose generalized forces are written at every Newton iterate from the
    rotation of that iterate (as the coupler writes the contact's loads)."""
    mbs, SC, n, _, m = _spinning_body()
    if generic:
        F = np.zeros((1, 6))
        F[0, 3:6] = tau - corr
        c6 = np.zeros((1, 6))
        c6[0, 3:6] = corr
        base, out, torque, rot = np.zeros(6), np.zeros(6), np.zeros((1, 3)), np.zeros((1, 3, 3))
        sd = mbs.systemData

        def loads(q):
            rotvec_matrix_core(np.asarray(REF[3:]) + np.asarray(q)[3:6], rot[0])
            generalized_loads_core(base, F, c6, np.zeros(3), rot, out, torque)
            return out.tolist()
        o = mbs.AddObject(ii.ObjectGenericODE2(nodeNumbers=[n], forceVector=loads(np.zeros(6))))

        def pre(mbs, t, it, dit):
            mbs.SetObjectParameter(o, "forceVector", loads(sd.GetODE2Coordinates()))
        mbs.SetPreNewtonResidualUserFunction(pre)
    else:
        mbs.AddLoad(ii.LoadTorqueVector(markerNumber=m, loadVector=list(tau)))
    return _solve(mbs)


def test_load_object_torque_equals_exudyn_torque_load():
    """A global torque through the load object (``R^T tau`` on the rotation coordinates,
    with the contact Jacobian's correction added) turns the body as Exudyn's
    ``LoadTorqueVector`` does, over 0.04 s in which it turns by 2.8 rad; the torque's global
    direction matters (a torque written in body axes, ``tau`` itself, turns it otherwise)."""
    tau = np.array([3e3, -2e3, 5e3])
    (qa, va), (qb, vb) = _run_torque(False, tau, None), _run_torque(True, tau, tau * 0.25)
    assert abs(qa[4] - 2.75) < 0.01            # the spin the 0.04 s gives
    np.testing.assert_allclose(qb, qa, rtol=0, atol=1e-12)
    np.testing.assert_allclose(vb, va, rtol=0, atol=1e-9)
    # the wrong transformation (identity) is seen
    mbs, SC, n, _, m = _spinning_body()
    mbs.AddObject(ii.ObjectGenericODE2(nodeNumbers=[n], forceVector=[0, 0, 0, *tau]))
    qc, _ = _solve(mbs, tight=False)
    assert np.max(np.abs(qc - qa)) > 1e-4


def test_predicted_rotation_is_exudyns_predictor():
    """The rotation :func:`predicted_rotations_core` gives at a step's start is the one
    Exudyn's GeneralizedAlpha predictor (Newton iterate 0) gives the node: the spinning body
    with a torque, 0.2 ms steps (14 mrad of turn a step). The rotation matrix at the step's
    start is up to 14e-3 off (entries, measured 9.9e-3 at least); the prediction 3.8e-7 at
    most, the order of the step's angular acceleration term ``h^2 |d omega / dt|``."""
    mbs, SC, n, _, m = _spinning_body()
    mbs.AddLoad(ii.LoadTorqueVector(markerNumber=m, loadVector=[3e3, -2e3, 5e3]))
    sd = mbs.systemData
    h = 2e-4
    start, rows = {}, []

    def rotation(q):
        R = np.zeros((3, 3))
        rotvec_matrix_core(np.asarray(REF[3:]) + np.asarray(q)[3:6], R)
        return R

    def pre_step(mbs, t):
        R = rotation(sd.GetODE2Coordinates())
        omega = R @ np.asarray(sd.GetODE2Coordinates_t())[3:6]   # nodes store R^T omega
        out = np.zeros((1, 3, 3))
        predicted_rotations_core(R[None], omega[None], h, out)
        start["R"], start["pred"] = R, out[0]
        return True

    def pre_newton(mbs, t, it, dit):
        if it == 0 and start:
            R = rotation(sd.GetODE2Coordinates())
            rows.append((np.abs(R - start["R"]).max(), np.abs(R - start["pred"]).max()))
    mbs.SetPreStepUserFunction(pre_step)
    mbs.SetPreNewtonResidualUserFunction(pre_newton)
    _solve(mbs, n_steps=50, h=h, tight=False)
    a = np.array(rows)
    assert len(a) == 50
    assert a[:, 0].min() > 5e-3
    assert a[:, 1].max() < 2e-6
