"""A run that starts inside a curve starts from the quasi-static curving equilibrium."""
from __future__ import annotations

import numpy as np
import pytest

from railexu.geometry import Alignment, RailLayout, TrackGeometry
from railexu.vehicle.contact_adapter import default_wheel_contact
from railexu.cosim.curving import quasi_static_curving_state
from railexu.vehicle.parameters import G_ACC, VehicleParameters
from railexu.cosim import run_vehicle

V = 110 / 3.6
S0 = 268.0           # leading wheelset; the whole coach (27 m) stands inside the circle 195-315 m
T_RUN = 1.2          # [s]: the leading wheelset ends at 304.7 m, still inside the circle
WHEELS = [(i, sd) for i in range(1, 5) for sd in ("left", "right")]


@pytest.fixture(scope="module")
def mid_curve():
    geo = TrackGeometry.case_study()
    p = VehicleParameters.default()
    r = run_vehicle(geo, p, speed=V, s_start=S0, s_end=S0 + T_RUN * V, dt=5e-4, progress=False)
    return geo, p, r


def test_no_start_transient_in_the_curve(mid_curve):
    """The acceptance of the curve start: started in the middle of the reference paper's curve
    (R = 500 m, cant 160 mm, 110 km/h), no wheel force (Q and Y, every wheel) exceeds 1.15 times
    its steady value (the mean over 0.6-1.2 s of the same run) in the first 0.2 s.

    Measured: 1.06 at most (Y of the inner leading wheel); the centred start of earlier versions
    reached 13.6 (Y of wheelset 3 on the outer rail, a flange impact).
    """
    _, _, r = mid_curve
    t = r["time"]
    early, late = t <= 0.2, t >= 0.6
    worst = 0.0
    for i, sd in WHEELS:
        for f in "QY":
            x = r[f"{f}_ws{i}_{sd}"]
            ratio = np.abs(x[early]).max() / abs(x[late].mean())
            worst = max(worst, ratio)
            assert ratio <= 1.15, (f, i, sd, ratio)
    assert worst > 1.0     # the steady value is a mean: the peak of the first 0.2 s lies above it


def test_initial_state_balances_the_curve(mid_curve):
    """Reference: the quasi-static force balance of a vehicle in a steady curve (closed form):
    horizontally the rails supply the centripetal force, ``sum Y = M v^2 / R``; vertically the
    weight, ``sum Q = M g`` (the paper's frame: Q global vertical, Y horizontal). Checked on the
    first recorded step, i.e. the initial state itself, within 2 % and 0.5 %."""
    _, p, r = mid_curve
    M = p.total_mass
    Ysum = sum(r[f"Y_ws{i}_{sd}"][0] for i, sd in WHEELS)
    Qsum = sum(r[f"Q_ws{i}_{sd}"][0] for i, sd in WHEELS)
    assert abs(Ysum / (M * V * V / 500.0) - 1) < 0.02, Ysum / (M * V * V / 500.0)
    assert abs(Qsum / (M * G_ACC) - 1) < 0.005, Qsum / (M * G_ACC)
    # the leading wheelset of each bogie starts against the outer (right) rail's flange
    assert r["y_ws1"][0] < -0.005 and r["y_ws3"][0] < -0.005


def test_straight_level_start_needs_no_prerun():
    """On straight level track the centred static state is the equilibrium: no pre-run."""
    geo = TrackGeometry(Alignment.straight(-30.0, 120.0), RailLayout.iberian())
    p = VehicleParameters.default()
    assert quasi_static_curving_state(geo, p, default_wheel_contact(geo, p), 40.0, V) is None


def test_lead_in_start_in_a_transition_arrives_as_a_run_from_the_straight():
    """A start early in the paper's first transition (leading wheelset at 150 m; the curvature
    under the coach from 1/3008 to 1/1143 1/m) against the reference of the same vehicle that
    ran into the transition from the straight (started at 100 m, centred and static: the
    equilibrium there), rigid rails, both at dt = 0.5 ms, compared at the same arc lengths of
    the leading wheelset over 151-157 m.

    ``quasi_static_start="lead_in"`` (case key ``run.transition_start = "lead_in"``): the
    leading wheelset's lateral position within 0.1 mm (measured 0.023 mm), the leading outer
    wheel's Y within 4 kN (measured 2.6 kN; median 0.38 kN), the wheelset's load within 1 kN on
    90 % of the samples (measured 0.23 kN; median 0.05 kN, one contact event 7.9 kN). Each
    wheel's Q is about 3 kN off the reference all along (median 3.0 kN, the two wheels in
    opposite senses; its cause is not isolated): bounded here at 4 kN, so that a change shows.
    The linear start (the default) is checked to be off by more than 1 mm (measured 5.7 mm;
    Y 15.8 kN on 10 % of the samples), so that the comparison tells the two apart.
    """
    geo = TrackGeometry.case_study()
    p = VehicleParameters.default()
    ref = run_vehicle(geo, p, speed=V, s_start=100.0, s_end=158.0, dt=5e-4, progress=False)
    lead = run_vehicle(geo, p, speed=V, s_start=150.0, s_end=158.0, dt=5e-4, progress=False,
                       quasi_static_start="lead_in")
    lin = run_vehicle(geo, p, speed=V, s_start=150.0, s_end=158.0, dt=5e-4, progress=False)

    def diff(r, key, lo, hi, against=ref):
        s = r["s_ws1"]
        m = (s >= lo) & (s <= hi)
        return np.abs(r[key][m] - np.interp(s[m], against["s_ws1"], against[key]))

    def load(r):
        return {"s_ws1": r["s_ws1"], "Q": r["Q_ws1_left"] + r["Q_ws1_right"]}

    assert diff(lead, "y_ws1", 151.0, 157.0).max() < 1e-4
    assert diff(lead, "Y_ws1_right", 151.0, 157.0).max() < 4e3
    assert np.percentile(diff(load(lead), "Q", 151.0, 157.0, load(ref)), 90) < 1e3
    for side in ("left", "right"):
        assert np.median(diff(lead, f"Q_ws1_{side}", 151.0, 157.0)) < 4e3
    assert diff(lin, "y_ws1", 151.0, 153.0).max() > 1e-3
