"""Vehicle-only runs and estimates: the Exudyn solver settings, the quasi-static curving
deflections of the sprung bodies, the suspension frequencies.

The run of a vehicle on rails (the co-simulation loop) is :func:`railexu.cosim.run_vehicle`.
"""
from __future__ import annotations

import math

import numpy as np

import exudyn as exu
from exudyn import itemInterface as ii

from .._validate import check_choice, check_positive
from .model import build_vehicle
from .parameters import G_ACC, VehicleParameters

__all__ = ["curving_offsets", "solver_settings", "suspension_frequencies", "JACOBIAN_UPDATES"]


#: Jacobian update policies of the vehicle's modified Newton (:func:`solver_settings`)
JACOBIAN_UPDATES = ("exudyn", "per_step", "eager")


def solver_settings(dt: float, t_end: float, spectral_radius: float = 0.8,
                    newton_tol: float = 1e-6,
                    jacobian_updates: str = "exudyn") -> exu.SimulationSettings:
    """Exudyn settings used by the vehicle runs.

    Parameters
    ----------
    dt : float, fixed time step [s]
    t_end : float, end time [s]
    spectral_radius : float, GeneralizedAlpha rho_inf [-]
    newton_tol : float, Newton relative tolerance [-]
    jacobian_updates : str, when the modified Newton iteration recomputes and factorises the
        Jacobian: ``"exudyn"`` Exudyn's defaults (after 8 iterations, or when an iteration
        reduces the error by less than a factor 2); ``"per_step"`` at every step
        (``modifiedNewtonJacUpdatePerStep``); ``"eager"`` after 2 iterations or when an
        iteration reduces the error by less than a factor 10 (with the contact's stiffness
        in the Jacobian, :class:`~railexu.vehicle.jacobian.ContactJacobian`, measured on the
        paper's case: half of Exudyn's time of ``"per_step"`` for 10-15 % more contact
        evaluations)
    """
    check_positive("dt", dt, "s")
    check_choice("jacobian_updates", jacobian_updates, JACOBIAN_UPDATES)
    ss = exu.SimulationSettings()
    ti = ss.timeIntegration
    ti.numberOfSteps = max(1, int(round(t_end / dt)))
    ti.endTime = ti.numberOfSteps * dt
    ti.verboseMode = int(__import__("os").environ.get("RAILEXU_VERBOSE", "0"))
    ti.adaptiveStep = False
    ti.newton.useModifiedNewton = True
    ti.newton.modifiedNewtonJacUpdatePerStep = jacobian_updates == "per_step"
    if jacobian_updates == "eager":
        ti.newton.maxModifiedNewtonIterations = 2
        ti.newton.modifiedNewtonContractivity = 0.1
    ti.newton.relativeTolerance = newton_tol
    ti.newton.absoluteTolerance = 1e-8
    ti.newton.maxIterations = 25
    ti.generalizedAlpha.spectralRadius = spectral_radius
    ti.generalizedAlpha.computeInitialAccelerations = True
    ti.discontinuous.maxIterations = 1
    ss.linearSolver.solverType = exu.LinearSolverType.EigenSparse
    ss.solution.file.write = False
    ss.solution.file.writeInitialValues = False
    ss.show.computationTime = False
    ss.show.statistics = False
    return ss


def curving_offsets(geometry, params: VehicleParameters, s_lead: float, speed: float) -> dict:
    """Quasi-static lateral deflections of the sprung bodies in a steady curve (linear estimate).

    Unbalanced lateral acceleration in the running plane, towards the curve centre:
    ``a = v^2 kappa cos(phi_c) - g h / d`` (``h`` cant, ``d`` cant base). Secondary: the car body
    moves by ``-m_cb a / (2 n_b k_sy)`` and rolls by
    ``phi = m_cb a (h_cb - h_s) / (n_b (2 k_sz b_s^2 + k_ar) - m_cb g (h_cb - h_s))`` outwards;
    primary: the bogies move by ``-(m_cb/n_b + m_bf) a / (2 n_a k_py)`` (``n_b`` bogies of
    ``n_a`` wheelsets; 2 and 2 for the four-axle coach). Evaluated at the car-body
    centre; returns ``{"carbody": (dy_cg, phi), "bogie": dy_bg}`` for :func:`build_vehicle`.

    Parameters
    ----------
    geometry : TrackGeometry
    params : VehicleParameters
    s_lead : float, arc length of wheelset 1 [m]
    speed : float [m/s]
    """
    al = geometry.alignment
    g = params.geometry
    n_b, n_a = params.n_bogies, int(g.wheelsets_per_bogie)
    half_w = 0.5 * g.wheelbase if n_a > 1 else 0.0
    sc = s_lead - half_w - 0.5 * (n_b - 1) * g.bogie_distance
    kap = float(al.curvature_at(np.atleast_1d(sc))[0])
    h = float(al.cant_at(np.atleast_1d(sc))[0])
    sinp = h / al.cant_base
    a = speed ** 2 * kap * math.sqrt(1 - sinp ** 2) - G_ACC * sinp
    S, P = params.secondary, params.primary
    m_cb, m_bf = params.carbody.mass, params.bogie.mass
    dh = g.h_carbody - g.h_secondary
    d_sec = -m_cb * a / (2 * n_b * S.ky)
    k_roll = n_b * (2 * S.kz * g.secondary_semi_spacing ** 2 + S.k_antiroll) - m_cb * G_ACC * dh
    phi = m_cb * a * dh / k_roll
    dy_bg = -((1.0 / n_b) * m_cb + m_bf) * a / (2 * n_a * P.ky)
    return {"carbody": (dy_bg + d_sec - dh * math.sin(phi), phi), "bogie": dy_bg}


def suspension_frequencies(params: VehicleParameters | None = None, t_end: float = 16.0,
                           dt: float = 2e-3) -> dict:
    """Car-body bounce and pitch frequencies [Hz], wheelsets fixed, dampers removed.

    Free-decay runs of the undamped suspension (all dampers set to 0) from an initial car-body
    vertical velocity (bounce) and pitch rate (pitch); the frequency is the mean zero-crossing
    rate of the car-body response. Cross-check: ``ComputeODE2Eigenvalues`` of the constrained
    system lists both among its eigenfrequencies (key ``"eigen_hz"``).

    Parameters
    ----------
    params : VehicleParameters or None
    t_end : float, length of each free-decay run [s]
    dt : float, time step [s]
    """
    from .parameters import VehicleParameters as _VP
    from ..geometry import Alignment
    if params is None:
        params = _VP.default()
    und = params.with_overrides({"primary.cx": 0.0, "primary.cy": 0.0, "primary.cz": 0.0,
                                 "primary.c_pitch": 0.0, "secondary.cz": 0.0,
                                 "secondary.cy": 0.0, "secondary.c_yaw": 0.0})
    al = Alignment.straight(-10.0, 40.0)
    out = {}
    for mode, dof in (("bounce", 2), ("pitch", 4)):
        m = build_vehicle(al, und, s_lead=25.0, speed=0.0, fix_wheelsets=True)
        n = m.nodes["carbody"][0]
        v0 = [0.0] * 6
        v0[dof] = 0.05 if mode == "bounce" else 0.005
        m.mbs.SetNodeParameter(n, "initialVelocities", v0)
        m.mbs.Assemble()
        ss = solver_settings(dt, t_end, spectral_radius=1.0)
        ss.timeIntegration.generalizedAlpha.useNewmark = True
        ss.timeIntegration.generalizedAlpha.useIndex2Constraints = True
        sens = m.mbs.AddSensor(ii.SensorNode(nodeNumber=n, storeInternal=True,
                                              outputVariableType=(exu.OutputVariableType.Displacement
                                                                  if mode == "bounce" else
                                                                  exu.OutputVariableType.Rotation)))
        m.mbs.Assemble()
        m.mbs.SolveDynamic(ss, solverType=exu.DynamicSolverType.GeneralizedAlpha)
        data = m.mbs.GetSensorStoredData(sens)
        x = data[:, 1 + (2 if mode == "bounce" else 1)]
        tt = data[:, 0]
        zc = np.nonzero(np.diff(np.signbit(x)))[0]
        # linear interpolation of the crossings
        tz = tt[zc] - x[zc] * (tt[zc + 1] - tt[zc]) / (x[zc + 1] - x[zc])
        out[mode] = float((len(tz) - 1) / (2.0 * (tz[-1] - tz[0])))
    m = build_vehicle(al, und, s_lead=25.0, speed=0.0, fix_wheelsets=True)
    m.mbs.Assemble()
    ev = m.mbs.ComputeODE2Eigenvalues(convert2Frequencies=False, useAbsoluteValues=True)[0]
    f = np.sqrt(np.abs(np.asarray(ev))) / (2 * math.pi)
    out["eigen_hz"] = np.sort(f[(f > 0.05) & (f < 5.0)])
    return out
