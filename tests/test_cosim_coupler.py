"""The co-simulation coupler without Exudyn: a one-mass "vehicle" on the real flexible track.

The vehicle is a rigid mass ``m`` (one wheelset carrying its share of a coach) moving at a
prescribed speed ``v`` along a straight track, free vertically, integrated by a Newmark
(trapezoidal, gamma = 1/2, beta = 1/4) scheme written here, with modified Newton on the mass
matrix only (as the Exudyn vehicle: the contact stiffness is not in the Jacobian). Its two
wheels touch the rails of :class:`railexu.track.TrackModel` through
:class:`railexu.cosim.flexible.FlexibleRails` by a Hertz spring ``N = C_H delta^(3/2)`` along
the rail's zeta. The :class:`railexu.cosim.coupler.Coupler` joins them: contact on every Newton
iterate against the rails of the last track step, track step on acceptance.

References
----------
* Static: the rail deflection under a slowly moving load is the static deflection of a beam
  on an elastic (Winkler) foundation, ``w0 = P beta / (2 k)``, ``beta = (k / (4 EI))^(1/4)``
  (Hetenyi 1946, Beams on Elastic Foundation; Timoshenko 1926), with the foundation modulus of
  pads and ballast in series per sleeper spacing; the contact approach is Hertz's closed form
  ``delta_0 = (P / C_H)^(2/3)``; the mean contact force is the weight (momentum balance).
* Order of convergence in ``dt`` of the forward-stepping scheme (the rail state lags by one
  step): measured from runs at ``dt, dt/2, dt/4`` against a run at ``dt/32``.
* Reuse of a step's last contact evaluation on later Newton iterates: the motion of the
  nominal contact points against rigid-body kinematics written here (``c = x + R b``,
  ``v_c = v + omega x R b``); a one-mass vehicle that carries the contact's closed-form
  Hertz stiffness ``dN/d delta = 1.5 C_H delta^(1/2)`` in its Newton iteration runs as the
  one that evaluates every iterate.
"""
from __future__ import annotations

import numpy as np
import pytest

from railexu.cosim.coupler import ClockError, Coupler, IterateReuse, nominal_point_motion_core
from railexu.cosim.flexible import FlexibleRails
from railexu.cosim.interfaces import WheelLayout
from railexu.geometry import Alignment, RailLayout, TrackGeometry
from railexu.track import TrackModel, TrackParameters


G = 9.81
P_WHEEL = 72950.0            # static wheel load [N] (the paper's 145.9 kN axle load)
MASS = 2 * P_WHEEL / G       # the one-mass vehicle [kg]
C_H = 1.0e11                 # Hertz constant [N/m^1.5]
R0 = 0.46                    # rolling radius [m]
S0 = 28.0                    # start arc length [m]


class HertzContact:
    """Two wheels on a flat rail crown: ``N = C_H delta^1.5`` along the rail's zeta, delta the
    approach of the lowest wheel point (``r0`` below the tape circle) into the crown."""

    def __init__(self, crown_height, e0):
        self.e0, self.r0, self.ch = float(e0), R0, float(crown_height)

    def evaluate(self, ws_pos, ws_rot, ws_vel, ws_omega, rail_pos, rail_frame, rail_vel,
                 rail_omega, full=True):
        n = ws_pos.shape[0]
        out = np.zeros((n, 12))
        qyx = np.zeros((n, 3))
        n_act = np.zeros(n, np.int64)
        for k in range(n):
            sg = 1.0 if k % 2 == 0 else -1.0
            z = rail_frame[k][:, 2]
            wheel = ws_pos[k] + sg * self.e0 * ws_rot[k][:, 1]
            crown = rail_pos[k] + self.ch * z
            delta = float((crown - wheel) @ z) + self.r0
            N = C_H * delta ** 1.5 if delta > 0 else 0.0
            F = N * z
            cp = wheel - self.r0 * z
            out[k, 0:3] = F
            out[k, 3:6] = np.cross(cp - ws_pos[k], F)
            out[k, 6:9] = -F
            out[k, 9:12] = np.cross(crown - rail_pos[k], -F)
            qyx[k] = (F[2], F[1], F[0])
            n_act[k] = 1 if N > 0 else 0
        return out, qyx, n_act

    def commit(self):
        pass


class OneMass:
    """The vehicle side seen by the coupler: q = (x, z), qt = (v, z_dot)."""

    def __init__(self):
        self.F = np.zeros((1, 6))
        self.ws_pos = np.zeros((1, 3))
        self.ws_rot = np.eye(3)[None].copy()
        self.ws_vel = np.zeros((1, 3))
        self.ws_omega = np.zeros((1, 3))

    def wheelset_states(self, q, qt):
        self.ws_pos[0] = (q[0], 0.0, q[1])
        self.ws_vel[0] = (qt[0], 0.0, qt[1])
        return self.ws_pos, self.ws_rot, self.ws_vel, self.ws_omega

    def write_loads(self, F, drive=None):
        self.F = np.array(F)

    def spin(self, qt):
        return np.zeros(1)

    def coupler_forces(self):
        return np.zeros(0)


@pytest.fixture(scope="module")
def track():
    p = TrackParameters()
    tg = TrackGeometry(Alignment.straight(0.0, 60.0), RailLayout.iberian())
    return tg, TrackModel.build(tg, p, "S2", 0.0, 60.0), p


class LinearizedOneMass(OneMass):
    """The one-mass vehicle with the contact's stiffness in its Newton iteration: the force it
    feels between two contact evaluations is the contact's linearisation about the evaluated
    height, ``F + k (z_eval - z)``, ``k = 2 * 1.5 C_H delta^(1/2)`` (two wheels; Hertz's law
    differentiated in closed form)."""

    contact_linearized = True

    def __init__(self):
        super().__init__()
        self._F = np.zeros((1, 6))
        self.z_eval = 0.0
        self.k = 0.0

    def write_loads(self, F, drive=None):
        self._F = np.array(F)
        self.z_eval = float(self.ws_pos[0, 2])
        delta = (max(self._F[0, 2], 0.0) / 2 / C_H) ** (2.0 / 3.0)   # per wheel, Hertz
        self.k = 2 * 1.5 * C_H * np.sqrt(delta)

    @property
    def F(self):
        F = self._F.copy()
        F[0, 2] += self.k * (self.z_eval - float(self.ws_pos[0, 2]))
        return F

    @F.setter
    def F(self, value):
        self._F = np.array(value)

    def newton_stiffness(self):
        return self.k


def _run(track, dt, t_end, v, dz0=0.0, predictor="none", zd0=0.0, vehicle=OneMass,
         reuse=None, probe=None):
    """Integrate the one-mass vehicle through the coupler; returns (t, z, Q, w_rail) arrays.

    The track starts in static equilibrium under the static wheel loads; the mass starts
    ``dz0`` [m] off the height of static contact (the contact force at t = 0 is then not the
    track's load: an inconsistent start) with the vertical velocity ``zd0`` [m/s].
    ``probe(coupler, vehicle, q, qt)`` is called after every Newton iterate."""
    tg, model, p = track
    rails = FlexibleRails(model, dt, predictor=predictor)
    # static start: the track under the two static wheel loads, the mass at the Hertz approach
    f = np.array([[0.0, 0.0, -P_WHEEL]] * 2)
    rails.static_equilibrium(np.array([0, 1]), np.array([S0, S0]), f, np.zeros((2, 3)))
    rp, rf, _, _ = rails.sections(np.array([0, 1]), np.array([S0, S0]))
    d0 = (P_WHEEL / C_H) ** (2.0 / 3.0)
    crown = rp[0] + tg.layout.crown_height * rf[0][:, 2]
    contact = HertzContact(tg.layout.crown_height, float(crown[1]))   # wheels above the crowns
    # the height at which the approach along the (inclined) zeta is delta_0: delta is linear
    # in z with slope -zeta_z
    z1 = float(crown[2]) + R0
    delta1 = float((crown - np.array([S0, crown[1], z1])) @ rf[0][:, 2]) + R0
    z = z1 + (delta1 - d0) / rf[0][2, 2] + dz0
    rec = {"t": [], "z": [], "Q": [], "w": [], "delta": []}

    def recorder(r):
        rec["t"].append(r.t)
        rec["z"].append(r.ws_pos[0, 2])
        rec["Q"].append(r.qyx[0, 0] + r.qyx[1, 0])
        rec["w"].append(r.rail.pos[0, 2])
        z_ = r.rail.frame[0][:, 2]
        rec["delta"].append(float((r.rail.pos[0] + contact.ch * z_ - r.wheel_pos[0]) @ z_) + R0)

    cl = tg.alignment.kernel_data
    coup = Coupler(rails, contact, cl, WheelLayout(1), np.array([S0]), dt, drive=None,
                   limits=None, recorders=[recorder], reuse=reuse)
    veh = vehicle()
    beta, gamma = 0.25, 0.5
    zd, t = float(zd0), 0.0
    coup.evaluate(veh, np.array([S0, z]), np.array([v, zd]), 0.0)
    a = (veh.F[0, 2] - MASS * G) / MASS
    n = int(round(t_end / dt))
    for k in range(1, n + 1):
        t = k * dt
        x = S0 + v * t
        zn, zdn, an = z, zd, a
        z = zn + dt * zdn + 0.5 * dt * dt * an
        for it in range(50):
            a = (z - zn - dt * zdn) / (beta * dt * dt) - (1 - 2 * beta) / (2 * beta) * an
            zd = zdn + dt * ((1 - gamma) * an + gamma * a)
            coup.on_iterate(veh, t, it, np.array([x, z]), np.array([v, zd]))
            if probe is not None:
                probe(coup, veh, np.array([x, z]), np.array([v, zd]))
            r = MASS * a - (veh.F[0, 2] - MASS * G)
            k_c = veh.newton_stiffness() if hasattr(veh, "newton_stiffness") else 0.0
            dz = -r / (MASS / (beta * dt * dt) + k_c)
            z += dz
            if abs(dz) < 1e-13:
                break
        a = (z - zn - dt * zdn) / (beta * dt * dt) - (1 - 2 * beta) / (2 * beta) * an
        zd = zdn + dt * ((1 - gamma) * an + gamma * a)
        coup.on_accept(veh, t, np.array([x, z]), np.array([v, zd]))
    return {k: np.asarray(v_) for k, v_ in rec.items()}, coup, rails


def _winkler(p: TrackParameters):
    """Winkler modulus per rail: pad in series with half the sleeper's ballast per spacing."""
    kp = p.pads.stiffness[2]
    kb = len(p.ballast_nodes) * p.ballast_below.stiffness[2] / 2
    k = 1.0 / (1.0 / kp + 1.0 / kb) / p.sleeper_spacing
    EI = p.rail.E * p.rail.I_eta
    return k, (k / (4 * EI)) ** 0.25


def test_slow_moving_mass_vs_winkler_and_hertz(track):
    """A mass moving at 2 m/s over one sleeper bay (0.6 m): the mean rail deflection under it
    within 20 % of the Winkler beam's ``w0 = P beta / (2 k)`` (the tolerance of the track's
    own static check: discrete supports, Timoshenko rail, coupled ballast), the mean contact
    force the weight within 0.5 %, and the mass height over the crown the Hertz approach
    ``delta_0 = (P / C_H)^(2/3)`` within 2 %."""
    tg, model, p = track
    v, dt = 2.0, 2e-4
    r, coup, rails = _run(track, dt, 0.6 / v, v)
    k, beta = _winkler(p)
    w0 = P_WHEEL * beta / (2 * k)
    # rail deflection: drop of the rail section centre below its unloaded height
    z_rail0 = float(tg.rail_centre_position(np.array([S0]), 0)[0, 2])
    w = z_rail0 - r["w"]
    assert np.mean(w) == pytest.approx(w0, rel=0.20)
    assert np.mean(r["Q"]) == pytest.approx(MASS * G, rel=5e-3)
    # approach: the mean contact force per wheel gives the approach by Hertz's closed form;
    # the geometric approach of the record must be it
    assert np.mean(r["delta"]) == pytest.approx((np.mean(r["Q"]) / 2 / C_H) ** (2.0 / 3.0),
                                                rel=0.02)
    assert coup.n_steps == len(r["t"]) == rails.n_track_steps


def test_clock_is_checked(track):
    """The rails advance only to the previous time plus dt: a skipped step is an error."""
    r, coup, rails = _run(track, 2e-4, 2e-4 * 3, 10.0)
    veh = OneMass()
    q = np.array([S0, r["z"][-1]])
    with pytest.raises(ClockError):
        coup.on_accept(veh, r["t"][-1] + 2 * 2e-4, q, np.array([10.0, 0.0]))


def test_order_of_convergence_in_dt(track):
    """The forward-stepping coupling's order in dt: the mass is released 0.1 mm above its
    static height at 20 m/s and bounces on the track for 25 ms (the contact force swings by
    more than its static value); the errors of the mass height and of the contact force
    histories at dt = 1e-4, 5e-5, 2.5e-5 s against a run at dt/32 = 3.125e-6 s (max over the
    common time grid) fall as dt^p. The module docstring of railexu.cosim.flexible claims first
    order (the rail state lags one step): the observed p must lie in 0.7..1.3 for both
    (measured here: p = 1.02, 1.08 for the height, 1.12, 1.13 for the force)."""
    v, T, dz0 = 20.0, 0.025, 1e-4
    dts = [1e-4, 5e-5, 2.5e-5]
    ref, _, _ = _run(track, dts[0] / 32, T, v, dz0)
    tc = np.arange(1, int(round(T / dts[0])) + 1) * dts[0]
    j = np.searchsorted(ref["t"], tc - 1e-12)
    errs = {"z": [], "Q": []}
    for dt in dts:
        r, _, _ = _run(track, dt, T, v, dz0)
        i = np.searchsorted(r["t"], tc - 1e-12)
        for key in errs:
            errs[key].append(float(np.max(np.abs(r[key][i] - ref[key][j]))))
    assert np.ptp(ref["Q"]) > MASS * G             # the case is dynamic (not trivial)
    for key, e in errs.items():
        p = np.log2(np.array(e[:-1]) / np.array(e[1:]))
        print(key, "errors", e, "observed orders", p)
        assert np.all((p > 0.7) & (p < 1.3)), (key, e, p)


def test_rail_predictor_order_in_dt(track):
    """The coupling's order in dt with the rail predictors ``"none"`` (the paper's scheme: the
    vehicle sees the rails of the last track step) and ``"secant"`` (``2 u_n - u_(n-1)``), on a
    bounce from a consistent start: the mass at its static height with a downward velocity of
    10 mm/s at 20 m/s, 25 ms, in contact all the time. Errors of the mass height and of the
    contact force histories at dt = 1e-4, 5e-5, 2.5e-5 s against a run at dt/32 = 3.125e-6 s
    (same predictor; max over the common time grid).

    Measured here: ``"none"`` first order (height 1.04, 1.10; force 1.18, 1.19), ``"secant"``
    second order (height 1.99, 1.99; force 1.98, 1.99) with errors 30 (height) and 4-12
    (force) times smaller. From an inconsistent start (the mass 20 um below its static height,
    the track in equilibrium under the static load: the load jumps at t = 0 and the track's
    Newmark starts from an acceleration that does not match it) both are first order in the
    height (1.04-1.10): that start, not the coupling, was the first-order error of the height
    seen with the secant. Asserted: ``"none"`` in 0.7..1.3, ``"secant"`` above 1.7, and the
    secant's errors at most 0.3 of the paper scheme's at every dt."""
    v, T, zd0 = 20.0, 0.025, -0.01
    dts = [1e-4, 5e-5, 2.5e-5]
    tc = np.arange(1, int(round(T / dts[0])) + 1) * dts[0]
    errs = {}
    for pred in ("none", "secant"):
        ref, _, _ = _run(track, dts[0] / 32, T, v, predictor=pred, zd0=zd0)
        assert ref["Q"].min() > 0.8 * MASS * G     # in contact all the time (smooth)
        assert np.ptp(ref["Q"]) > 0.1 * MASS * G   # and dynamic
        j = np.searchsorted(ref["t"], tc - 1e-12)
        errs[pred] = {"z": [], "Q": []}
        for dt in dts:
            r, _, _ = _run(track, dt, T, v, predictor=pred, zd0=zd0)
            i = np.searchsorted(r["t"], tc - 1e-12)
            for key in ("z", "Q"):
                errs[pred][key].append(float(np.max(np.abs(r[key][i] - ref[key][j]))))

    def order(e):
        return np.log2(np.array(e[:-1]) / np.array(e[1:]))
    for pred in ("none", "secant"):
        print(pred, {k: (e, order(e)) for k, e in errs[pred].items()})
    for key in ("z", "Q"):
        p_none, p_sec = order(errs["none"][key]), order(errs["secant"][key])
        assert np.all((p_none > 0.7) & (p_none < 1.3)), (key, errs["none"][key], p_none)
        assert np.all(p_sec > 1.7), (key, errs["secant"][key], p_sec)
        ratio = np.array(errs["secant"][key]) / np.array(errs["none"][key])
        assert np.all(ratio < 0.3), (key, ratio)


def test_rail_predictor_is_checked(track):
    """An unknown predictor is refused by name."""
    from railexu._validate import ParameterError
    with pytest.raises(ParameterError, match="predictor"):
        FlexibleRails(track[1], 1e-4, predictor="quadratic")


def test_nominal_point_motion_against_rigid_body_kinematics():
    """The largest motion of the wheels' nominal contact points between two wheelset states
    (the criterion of the iterate reuse) equals rigid-body kinematics written here:
    ``c = x + R b`` with ``b = (0, sign e0, -r0)`` and ``v_c = v + omega x (R b)``."""
    from scipy.spatial.transform import Rotation
    rng = np.random.default_rng(3)
    n_ws, e0, r0 = 3, 0.7975, 0.43
    ws = np.repeat(np.arange(n_ws), 2).astype(np.int64)
    sign = np.tile([1.0, -1.0], n_ws)
    x1, v1, w1 = (rng.normal(size=(n_ws, 3)) for _ in range(3))
    R1 = Rotation.random(n_ws, random_state=4).as_matrix()
    # a second state: small changes of every quantity
    x2 = x1 + 1e-6 * rng.normal(size=(n_ws, 3))
    v2 = v1 + 1e-4 * rng.normal(size=(n_ws, 3))
    w2 = w1 + 1e-3 * rng.normal(size=(n_ws, 3))
    dR = Rotation.from_rotvec(1e-5 * rng.normal(size=(n_ws, 3))).as_matrix()
    R2 = np.einsum("nij,njk->nik", dR, R1)
    ref = (x1[ws].copy(), R1[ws].copy(), v1[ws].copy(), w1[ws].copy())
    dx, dv = nominal_point_motion_core(ws, sign, e0, r0, x2, R2, v2, w2, *ref)
    b = np.stack([np.zeros(2 * n_ws), sign * e0, -r0 * np.ones(2 * n_ws)], axis=1)
    arm1 = np.einsum("kij,kj->ki", R1[ws], b)
    arm2 = np.einsum("kij,kj->ki", R2[ws], b)
    c1, c2 = x1[ws] + arm1, x2[ws] + arm2
    vc1 = v1[ws] + np.cross(w1[ws], arm1)
    vc2 = v2[ws] + np.cross(w2[ws], arm2)
    assert dx == pytest.approx(np.abs(c2 - c1).max(), rel=1e-12)
    assert dv == pytest.approx(np.abs(vc2 - vc1).max(), rel=1e-12)
    assert nominal_point_motion_core(ws, sign, e0, r0, x1, R1, v1, w1, *ref) == (0.0, 0.0)


@pytest.mark.parametrize("data", [{"dx": 0.0}, {"dx": 1e-3}, {"dv": -1.0}])
def test_iterate_reuse_checks_its_bounds(data):
    from railexu._validate import ParameterError
    with pytest.raises(ParameterError, match=next(iter(data))):
        IterateReuse(**data)


def test_reused_iterates_match_evaluated_ones(track):
    """A one-mass vehicle with the contact's closed-form Hertz stiffness in its Newton
    iteration (``LinearizedOneMass``), 0.06 s at 30 m/s from 0.1 mm above its static contact
    height (a bouncing start), with the reuse (1 nm, 10 um/s):

    * at every reused iterate the force the mass feels (the last evaluation's, linearised)
      equals a fresh Hertz evaluation at the iterate within 0.01 N (the linearisation's error
      over 1 nm is ``0.5 dk/d delta dx^2``, about 1e-5 N, plus the closed-form stiffness'
      neglect of the rail inclination, about 3e-3 N);
    * the first iterate of every step is evaluated, most late iterates are not;
    * the contact force and the height follow the run that evaluates every iterate within
      2e-4 of the weight (29 N; measured 1.1e-4, growing over the run: per step the recorded
      force is that of an iterate within 1 nm of the converged one, ``k dx`` = 2.7 N, and
      the lightly damped mass-on-track oscillation carries such differences on) and 5 nm;
    * a vehicle without the contact's linearisation evaluates every iterate."""
    from railexu.cosim.fused import wheel_states_core
    dt, t_end, v = 2e-4, 0.06, 30.0
    kw = dict(dz0=1e-4)
    seen = {"n": 0, "err": []}

    def probe(coup, veh, q, qt):
        if coup.n_reused == seen["n"]:
            return
        seen["n"] = coup.n_reused
        ws = veh.wheelset_states(q, qt)
        b = [np.empty_like(a) for a in coup._wheel_buf]
        wheel_states_core(coup._ws, *ws, *b)
        rails = coup.rails.sections(coup._side, coup.kin.s_wheel)
        out, _, _ = coup.contact.evaluate(*b, *rails)
        seen["err"].append(abs(out[0, 2] + out[1, 2] - veh.F[0, 2]))

    ra, ca, _ = _run(track, dt, t_end, v, vehicle=LinearizedOneMass, **kw)
    rb, cb, _ = _run(track, dt, t_end, v, vehicle=LinearizedOneMass, reuse=IterateReuse(),
                     probe=probe, **kw)
    n = cb.n_steps
    assert ca.n_reused == 0 and cb.n_reused > 0.3 * n
    assert len(seen["err"]) == cb.n_reused and max(seen["err"]) < 0.01
    assert cb.n_eval >= n + 1                      # every step's first iterate (+ the start)
    assert cb.n_eval < 0.85 * ca.n_eval
    np.testing.assert_allclose(rb["Q"], ra["Q"], rtol=0, atol=2e-4 * MASS * G)
    np.testing.assert_allclose(rb["z"], ra["z"], rtol=0, atol=5e-9)
    assert np.ptp(ra["Q"]) > 0.2 * MASS * G       # the start bounces: the forces change
    _, cc, _ = _run(track, dt, 0.01, v, reuse=IterateReuse(), **kw)
    assert cc.n_reused == 0
