"""The contact's stiffness in Exudyn's Newton Jacobian (railexu.vehicle.jacobian): the physics is
unchanged, the contact evaluations per step drop.

References: Exudyn's own connector law (``GetObjectOutput`` of the
``ObjectConnectorRigidBodySpringDamper``) for the cancelled force; Hertz's law ``Q ~ delta^1.5``
(Hertz 1882; Johnson, *Contact Mechanics*, 1985, eq. 4.23) for the measured vertical contact
stiffness ``dQ/d delta = 1.5 Q / delta``; the run without the connectors for the wheel forces.
"""
from __future__ import annotations

import numpy as np
import pytest

import exudyn as exu

from railexu.cosim import run_vehicle
from railexu.cosim.runner import make_vehicle
from railexu.geometry import Alignment, RailLayout, TrackGeometry
from railexu.vehicle.parameters import VehicleParameters

V = 110 / 3.6


@pytest.mark.parametrize("spin", [0.0, 0.22])
def test_correction_cancels_exudyn_connector_force(spin):
    """The force and torque the adapter adds to the wheelset loads equal the connectors'
    force and torque as Exudyn computes them (``GetObjectOutput``, joint frame), in a curve
    with the measured, full 3x3 / 6x6 stiffness and damping and the wheelsets moving; also
    with the wheelsets turned by ``spin`` [rad] about their axles since marker 1's frame was
    set (the rotation they reach between two resets, ``reset_distance / r0``): with zero
    rotational stiffness the connector's force does not depend on it."""
    tg = TrackGeometry.case_study()
    model, coup = make_vehicle(tg, VehicleParameters.default(), V, 200.0,
                               quasi_static_start="linear", dt=2e-4)
    ad = coup.vehicle
    jac = ad.jacobian
    assert np.abs(jac.D).max() > 1e5 and np.abs(jac.K).max() > 1e8
    sd = model.mbs.systemData
    q = sd.GetODE2Coordinates()
    for a, d in enumerate((1e-5, -2e-5, 3e-5)):   # off the offsets: a spring force too
        q[ad.idx + a] += d
    if spin:
        from exudyn.rigidBodyUtilities import RotationMatrix2RotationVector, RotationVector2RotationMatrix
        for j in ad.idx:
            R = RotationVector2RotationMatrix(q[j + 3:j + 6]) @ RotationVector2RotationMatrix([0.0, spin, 0.0])
            q[j + 3:j + 6] = RotationMatrix2RotationVector(R)
    sd.SetODE2Coordinates(q, configuration=exu.ConfigurationType.Current)
    ad.wheelset_states(sd.GetODE2Coordinates(), sd.GetODE2Coordinates_t())
    c = jac.correction(ad.ws_pos, ad.ws_vel, ad.ws_omega)
    OV = exu.OutputVariableType
    for i, o in enumerate(jac.objects):
        f = jac.A[i] @ np.asarray(model.mbs.GetObjectOutput(o, OV.ForceLocal), float)
        m = jac.A[i] @ np.asarray(model.mbs.GetObjectOutput(o, OV.TorqueLocal), float)
        np.testing.assert_allclose(c[i, :3], f, rtol=1e-9, atol=1e-6)
        np.testing.assert_allclose(c[i, 3:], m, rtol=1e-9, atol=1e-6)
        assert np.abs(f).max() > 1e2


def test_measured_vertical_stiffness_is_hertz():
    """The measured vertical stiffness of a centred wheelset on straight track is that of its
    two Hertz contacts, ``k = sum_wheels 1.5 N / delta`` (``N`` the normal force, ``delta`` the
    normal approach of each contact), within 3 % (the contact normal is tilted by the rail
    inclination and the contact angle)."""
    from railexu.contact import forces as cf
    p = VehicleParameters.default()
    tg = TrackGeometry(Alignment.straight(-30.0, 100.0), RailLayout.iberian())
    model, coup = make_vehicle(tg, p, V, 0.0, quasi_static_start=False, dt=2e-4)
    sd = model.mbs.systemData
    K, D = coup.contact_jacobian(coup.vehicle, sd.GetODE2Coordinates(), sd.GetODE2Coordinates_t())
    reg = np.asarray(coup.contact.out_reg)
    act = reg[:, :, cf.O_DELTA] > 0
    k_wheel = np.where(act, 1.5 * reg[:, :, cf.O_N] / np.where(act, reg[:, :, cf.O_DELTA], 1.0),
                       0.0).sum(axis=1)
    k_hertz = k_wheel[0::2] + k_wheel[1::2]
    assert np.all(k_hertz > 1e9)
    np.testing.assert_allclose(K[:, 2, 2], k_hertz, rtol=0.03)
    # the longitudinal creep force acts as a damper on the forward velocity (Kalker: F = -f xi)
    assert np.all(D[:, 0, 0] > 0)


@pytest.fixture(scope="module")
def curve_runs():
    tg = TrackGeometry.case_study()
    kw = dict(s_start=200.0, s_end=203.0, dt=2e-4, progress=False, newton_tol=1e-6)
    return (run_vehicle(tg, contact_jacobian=False, **kw),
            run_vehicle(tg, contact_jacobian=True, contact_reuse=None, **kw))


def test_connectors_leave_the_physics_unchanged(curve_runs):
    """Two runs on the paper's curve (200-203 m from the quasi-static curving state, flange
    contact on the leading outer wheel), with and without the connectors, same Newton
    tolerance (1e-6): every wheel force agrees within 5 N + 1e-4 of it (forces of 40-105 kN)
    at every step, the lateral wheelset offsets (up to 7 mm) within 1e-6 m (both runs
    converge to the Newton tolerance, not to round-off)."""
    a, b = curve_runs
    assert a.n_steps == b.n_steps > 450
    for name in a.channels:
        if name[:2] in ("Q_", "Y_", "X_") and "_tp" not in name:
            np.testing.assert_allclose(b[name], a[name], rtol=1e-4, atol=5.0, err_msg=name)
        if name.startswith("y_ws"):
            np.testing.assert_allclose(b[name], a[name], rtol=0, atol=1e-6, err_msg=name)
    assert np.abs(a["Y_ws1_right"]).max() > 3e4


def test_connectors_reduce_the_contact_evaluations(curve_runs):
    """The contact's stiffness in the Jacobian: fewer contact evaluations per step (measured
    7.9 -> 4.1 at this tolerance, 2.6 at the runs' default 1e-4)."""
    a, b = curve_runs
    ea, eb = a.n_contact_evaluations / a.n_steps, b.n_contact_evaluations / b.n_steps
    assert eb < 0.7 * ea, (ea, eb)


def test_reused_iterates_feel_the_contact(monkeypatch):
    """Newton iterates that reuse the step's last contact evaluation
    (:class:`railexu.cosim.coupler.IterateReuse`, the defaults) on the paper's curve,
    200-201.5 m (flange contact on the leading outer wheel): the force each wheelset feels
    there, the evaluated iterate's load plus the connectors' linear change
    (``F_eval + c(x_eval) - c(x)``, ``c`` the cancelling correction, equal to Exudyn's
    connector output by the test above), agrees with a fresh full contact evaluation at the
    iterate within 15 N on wheelset loads up to 170 kN (measured 12.4 N, in the vertical force
    of the rear wheelset: the hysteretic normal damping, whose measured damping is up to 1 m
    old, over the 10 um/s of the criterion; below the up to 50 N that the Newton tolerance
    1e-4 itself leaves, see :func:`railexu.cosim.run_vehicle`); the moments within 15 N m, the
    force's bound at the lever of a contact point about the wheelset centre (at most 0.9 m:
    0.75 m lateral, 0.45 m radius; measured 11.8 N m, 3.8 N m on another Newton path, with
    the torques written as Exudyn loads).
    Most steps reuse at least one iterate."""
    from railexu.cosim.coupler import Coupler
    rows = []
    orig = Coupler.on_iterate

    def on_iterate(self, vehicle, t, newton_it, q, qt):
        n0 = self.n_reused
        orig(self, vehicle, t, newton_it, q, qt)
        if self.n_reused == n0:
            return
        jac = vehicle.jacobian
        pos, _, vel, omega = (np.ascontiguousarray(a[0::2]) for a in self._wheel_buf)
        felt = vehicle._F + jac.correction(pos, vel, omega)   # the loads written, x_eval
        vehicle.wheelset_states(q, qt)
        felt = felt - jac.correction(vehicle.ws_pos, vehicle.ws_vel, vehicle.ws_omega)
        keep = (self.out_wheel.copy(), self.qyx.copy(), self.n_active.copy(),
                [b.copy() for b in self._wheel_buf])
        self.evaluate(vehicle, q, qt, t, write=False, full=True)
        fresh = self.out_wheel[0::2, :6] + self.out_wheel[1::2, :6]
        rows.append((np.abs(felt[:, :3] - fresh[:, :3]).max(),
                     np.abs(felt[:, 3:] - fresh[:, 3:]).max(), np.abs(fresh[:, :3]).max()))
        self.out_wheel, self.qyx, self.n_active = keep[:3]
        for d, s in zip(self._wheel_buf, keep[3]):
            d[...] = s
        vehicle.wheelset_states(q, qt)

    monkeypatch.setattr(Coupler, "on_iterate", on_iterate)
    res = run_vehicle(TrackGeometry.case_study(), s_start=200.0, s_end=201.5, dt=2e-4,
                      progress=False)
    a = np.array(rows)
    print(f"reused {len(a)} of {res.n_steps} steps: force max {a[:, 0].max():.2f} N, "
          f"median {np.median(a[:, 0]):.2f} N; moment max {a[:, 1].max():.2f} N m")
    assert res.info["n_reused"] == len(a) > 0.4 * res.n_steps
    assert a[:, 2].max() > 1.2e5
    assert a[:, 0].max() < 15.0 and a[:, 1].max() < 15.0


def test_checked_stiffness_keeps_the_measured_where_it_agrees():
    """:func:`railexu.cosim.coupler.checked_stiffness`, wheelset by wheelset: a measured matrix
    within 50 % (Frobenius) of the normal stiffness is kept as it is, one inflated by a jump
    (a force jump of 30 kN over the 0.1 um difference step in one entry) is replaced by the
    normal stiffness; the rows are independent. Bad input: a clear error."""
    from railexu._validate import ParameterError
    from railexu.cosim.coupler import checked_stiffness
    n = np.array([0.0, -0.37, 0.93])
    normal = np.array([2e9 * np.outer(n, n), 1e9 * np.eye(3), 1.5e9 * np.eye(3)])
    measured = normal.copy()
    measured[0, 1, 1] += 2e7             # the gravitational stiffness: kept
    measured[1, 2, 2] += 3e4 / 1e-7      # a jump: replaced
    measured[2] *= 1.4                   # 40 % off: kept
    out = checked_stiffness(measured, normal)
    np.testing.assert_array_equal(out[0], measured[0])
    np.testing.assert_array_equal(out[1], normal[1])
    np.testing.assert_array_equal(out[2], measured[2])
    with pytest.raises(ParameterError, match="spread"):
        checked_stiffness(measured, normal, spread=0.0)
    with pytest.raises(ParameterError, match="shapes"):
        checked_stiffness(measured[:2], normal)
