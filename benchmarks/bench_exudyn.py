"""Exudyn's own cost per step for the vehicle model, without the contact: the floor of the
"Exudyn time per step" of a coupled run.

Usage (from the repository root)::

    python benchmarks/bench_exudyn.py [--steps N] [--repeat R] [--joint generic|revolute|both]

The bundled coach (car body, two bogies, four wheelsets, eight axleboxes on revolute joints,
the primary and secondary suspensions, the load object) is built on straight track as the runs
build it (:func:`railexu.vehicle.model.build_vehicle`), and each wheelset stands on linear
spring-dampers to the ground in place of the wheel-rail contact: vertical ``2e9 N/m`` (about
the Hertz stiffness of its two tread contacts), lateral ``2e7 N/m`` (about the gravitational
stiffness). It runs ``N`` steps of the coupled runs' time step (0.2 ms) at 110 km/h with the
runs' solver settings (:func:`railexu.vehicle.run.solver_settings`, Newton tolerance 1e-4,
``jacobian_updates="eager"``), ``R`` times. Printed per repetition: the wall time per step
[us] and Newton iterations and Jacobians per step (Exudyn's own counters); then Exudyn's
timer split of the last repetition [% of its total]. No user function is called, so all of
it is Exudyn. ``--joint revolute`` builds the axlebox joints as ``RevoluteJointZ`` instead of
``GenericJoint`` (the same joint).
"""
from __future__ import annotations

import argparse
import sys
import time

import numpy as np

__all__ = ["measure", "main"]

#: Exudyn timers printed, in the order of its own statistics
TIMERS = ("factorization", "newtonIncrement", "integrationFormula", "ODE2RHS", "AERHS",
          "totalJacobian", "reactionForces", "massMatrix", "postNewton", "overhead")


def _build(joint: str):
    import exudyn as exu
    import exudyn.itemInterface as ii

    import railexu.vehicle.model as vm
    from railexu.geometry import Alignment
    from railexu.vehicle.parameters import VehicleParameters

    generic = ii.GenericJoint
    if joint == "revolute":
        # the model builder's revolute joints (rotation about the axle, body y, free) as
        # RevoluteJointZ with the axle as the joint's z axis on both markers; any other
        # GenericJoint as it is
        axle_z = [[1.0, 0.0, 0.0], [0.0, 0.0, 1.0], [0.0, -1.0, 0.0]]

        def revolute(**kw):
            if list(kw.get("constrainedAxes", ())) != [1, 1, 1, 1, 0, 1]:
                return generic(**kw)
            return ii.RevoluteJointZ(markerNumbers=kw["markerNumbers"],
                                     rotationMarker0=axle_z, rotationMarker1=axle_z)
        ii.GenericJoint = revolute      # the module railexu.vehicle.model builds from
    try:
        m = vm.build_vehicle(Alignment.straight(-10.0, 400.0), VehicleParameters.default(),
                             s_lead=25.0, speed=110 / 3.6)
    finally:
        ii.GenericJoint = generic
    mbs = m.mbs
    ground = mbs.AddObject(ii.ObjectGround())
    OV, CT = exu.OutputVariableType, exu.ConfigurationType
    for b in m.bodies["wheelset"]:
        p = mbs.GetNodeOutput(mbs.GetObject(b)["nodeNumber"], OV.Position, CT.Reference)
        mw = mbs.AddMarker(ii.MarkerBodyPosition(bodyNumber=b, localPosition=[0.0, 0.0, 0.0]))
        mg = mbs.AddMarker(ii.MarkerBodyPosition(bodyNumber=ground, localPosition=list(p)))
        mbs.AddObject(ii.CartesianSpringDamper(markerNumbers=[mg, mw], stiffness=[0.0, 2e7, 2e9],
                                               damping=[0.0, 1e4, 1e5]))
    mbs.Assemble()
    return mbs


def measure(steps: int = 3000, joint: str = "generic") -> dict:
    """One run of ``steps`` steps of 0.2 ms (module docstring).

    Parameters
    ----------
    steps : int, number of time steps [-]
    joint : str, ``"generic"`` (the runs' ``GenericJoint``) or ``"revolute"``

    Returns
    -------
    dict with ``us_step`` [us], ``newton_per_step``, ``jacobians_per_step`` [-] and
    ``timers`` (Exudyn's timer name -> share of its total [-])
    """
    import exudyn as exu

    from railexu.vehicle.run import solver_settings

    mbs = _build(joint)
    dt = 2e-4
    ss = solver_settings(dt, steps * dt, newton_tol=1e-4, jacobian_updates="eager")
    ss.timeIntegration.verboseMode = 0
    ss.show.computationTime = True      # Exudyn's timers on (printed only when verbose)
    solver = exu.MainSolverImplicitSecondOrder()
    t0 = time.perf_counter()
    solver.SolveSystem(mbs, ss)
    wall = time.perf_counter() - t0
    tm = solver.timer
    total = max(float(tm.total), 1e-12)
    return {"us_step": wall / steps * 1e6,
            "newton_per_step": solver.it.newtonStepsCount / steps,
            "jacobians_per_step": solver.it.newtonJacobiCount / steps,
            "timers": {k: float(getattr(tm, k)) / total for k in TIMERS}}


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--steps", type=int, default=3000, help="time steps of 0.2 ms per run")
    ap.add_argument("--repeat", type=int, default=3, help="runs")
    ap.add_argument("--joint", choices=("generic", "revolute", "both"), default="generic",
                    help="the axlebox joints' Exudyn object (both: alternating, the same phase "
                         "of the machine)")
    a = ap.parse_args(argv)
    joints = ("generic", "revolute") if a.joint == "both" else (a.joint,)
    last = {}
    for i in range(a.repeat):
        for j in joints:
            r = last[j] = measure(a.steps, j)
            print(f"run {i + 1}, {j:8s}: {r['us_step']:7.1f} us/step, {r['newton_per_step']:.2f} "
                  f"Newton iterations and {r['jacobians_per_step']:.3f} Jacobians per step")
    for j, r in last.items():
        print(f"Exudyn's timers ({j}, last run): " + ", ".join(
            f"{k} {100 * v:.1f} %" for k, v in r["timers"].items() if v > 0.005))
    return 0


if __name__ == "__main__":
    sys.exit(main())
