"""Rigid rails' sections against closed forms.

References (elementary geometry of the rail layout, ``conventions.py``):

* on a straight, level alignment a rail's cross-section centre moves along the track axis,
  ``p(s) = p(s_0) + (s - s_0) e_x``, with a constant frame, to the alignment's end (a table
  of the sections once used the nominal step for a shorter last interval and was off by
  25 mm there);
* on a level, uncanted circular curve of radius ``R`` (heading 0 at s = 0, curving left) the
  centreline is ``(R sin(s/R), R (1 - cos(s/R)), 0)``; the rail of side sign ``sg`` (+1 left)
  rolled by ``phi = sg atan(i)`` has its section centre at the horizontal distance
  ``R - sg (d + h_c sin|phi|)`` from the circle's centre and ``h_c cos(phi)`` below the
  centreline, its ``xi`` along the circle's tangent and its ``zeta`` in the plane normal to it
  at ``phi`` from the vertical.
"""
from __future__ import annotations

import numpy as np
import pytest

from railexu.geometry import Alignment, RailLayout, TrackGeometry
from railexu.vehicle.rigid import RigidRails


@pytest.mark.parametrize("length", [10.0, 10.05, 10.0001])
def test_straight_rails_are_straight_to_the_end(length):
    tg = TrackGeometry(Alignment.straight(0.0, length), RailLayout.iberian())
    rr = RigidRails(tg)
    s = np.concatenate([np.linspace(0.0, length, 301), np.linspace(length - 0.15, length, 31)])
    for side in (0, 1):
        p, f, v, w = rr.sections(np.full(s.size, side), s)
        p0 = p[0]
        expect = p0 + np.outer(s - s[0], [1.0, 0.0, 0.0])
        assert np.abs(p - expect).max() < 1e-11
        assert np.abs(f - f[0]).max() < 1e-12
        assert not v.any() and not w.any()


@pytest.mark.parametrize("R", [300.0, 1500.0])
def test_circular_curve_closed_form(R):
    lay = RailLayout.iberian()
    L = 120.0
    al = Alignment(stations=[0.0, L], curvature=[1.0 / R, 1.0 / R], cant=[0.0, 0.0],
                   grade=[0.0, 0.0], cant_base=lay.rail_centre_distance)
    rr = RigidRails(TrackGeometry(al, lay))
    s = np.linspace(0.0, L, 241)
    centre = np.array([0.0, R, 0.0])
    d, hc = lay.half_distance, lay.crown_height
    phi0 = np.arctan(lay.inclination)
    for side, sg in ((0, 1.0), (1, -1.0)):
        p, f, _, _ = rr.sections(np.full(s.size, side), s)
        rho = np.hypot(p[:, 0] - centre[0], p[:, 1] - centre[1])
        np.testing.assert_allclose(rho, R - sg * (d + hc * np.sin(phi0)), rtol=0, atol=1e-7)
        np.testing.assert_allclose(p[:, 2], -hc * np.cos(phi0), rtol=0, atol=1e-12)
        t = np.stack([np.cos(s / R), np.sin(s / R), 0.0 * s], axis=1)
        np.testing.assert_allclose(f[:, :, 0], t, rtol=0, atol=1e-7)
        # zeta: at phi from the vertical, leaning towards the track centre (towards -sg l)
        n_left = np.stack([-np.sin(s / R), np.cos(s / R), 0.0 * s], axis=1)
        zeta = -np.sin(sg * phi0) * n_left + np.cos(sg * phi0) * np.array([0.0, 0.0, 1.0])
        np.testing.assert_allclose(f[:, :, 2], zeta, rtol=0, atol=1e-7)
        np.testing.assert_allclose(np.einsum("kij,kil->kjl", f, f), np.broadcast_to(np.eye(3), f.shape),
                                   rtol=0, atol=1e-12)


def test_case_study_matches_the_layout_definition():
    """On the paper's track (transitions, cant) the sections are the layout's own definition
    (``TrackGeometry.rail_centre_position`` and ``rail_frame``) to round-off."""
    tg = TrackGeometry.case_study()
    rr = RigidRails(tg)
    s = np.linspace(tg.alignment.s_min, tg.alignment.s_max, 997)
    for side in (0, 1):
        p, f, _, _ = rr.sections(np.full(s.size, side), s)
        np.testing.assert_allclose(p, tg.rail_centre_position(s, side), rtol=0, atol=1e-9)
        np.testing.assert_allclose(f, tg.rail_frame(s, side), rtol=0, atol=1e-12)
