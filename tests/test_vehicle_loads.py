"""The vehicle's load object: applied forces as the generalized forces of one
``ObjectGenericODE2`` (railexu.vehicle.model, railexu.vehicle.adapter) against Exudyn's own
``LoadForceVector`` and ``LoadMassProportional`` on a spinning, translating rigid body."""
from __future__ import annotations

import numpy as np

import exudyn as exu
import exudyn.itemInterface as ii

from railexu.vehicle.adapter import generalized_loads_core


def _run(generic: bool):
    SC = exu.SystemContainer()
    mbs = SC.AddSystem()
    n = mbs.AddNode(ii.NodeRigidBodyRotVecLG(referenceCoordinates=[0, 0, 0, 0.1, 0.2, 0.3],
                                             initialVelocities=[30.0, 0, 0, 0.5, 70.0, 0.2]))
    b = mbs.AddObject(ii.ObjectRigidBody(mass=1800.0, inertia=[900, 120, 900, 0, 0, 0],
                                         nodeNumber=n))
    m = mbs.AddMarker(ii.MarkerBodyRigid(bodyNumber=b, localPosition=[0, 0, 0]))
    F = np.array([[1.2e3, -4e4, 9e4, 0.0, 0.0, 0.0]])
    g = [0.0, 0.0, -9.81]
    if generic:
        base = np.zeros(12)
        base[0:3] = 1800.0 * np.array(g)
        out = np.zeros(12)
        generalized_loads_core(base, F, np.zeros((1, 6)), np.array([5.0, 6.0, 7.0]), out,
                               np.zeros((1, 3)))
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
    mbs.Assemble()
    s = exu.SimulationSettings()
    s.timeIntegration.numberOfSteps = 200
    s.timeIntegration.endTime = 0.04
    s.timeIntegration.verboseMode = 0
    s.solution.file.write = False
    s.timeIntegration.newton.relativeTolerance = 1e-12
    s.timeIntegration.newton.absoluteTolerance = 1e-12
    mbs.SolveDynamic(s)
    return np.array(mbs.systemData.GetODE2Coordinates())


def test_load_object_equals_exudyn_loads():
    """Gravity, a wheelset force and the drive through the load object move the bodies as
    Exudyn's loads do (spin 70 rad/s: the generalized force of a global force at the node is
    the force on its displacement coordinates, whatever the rotation)."""
    a, b = _run(False), _run(True)
    assert abs(a[2] - (-0.5 * 9.81 * 0.04 ** 2 + 0.5 * 9e4 / 1800.0 * 0.04 ** 2)) < 1e-9
    np.testing.assert_allclose(b, a, rtol=0, atol=1e-12)
