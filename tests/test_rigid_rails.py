"""Rigid rails' tabulated sections against closed forms.

Reference: on a straight, level alignment a rail's cross-section centre moves along the
track axis, ``p(s) = p(s_0) + (s - s_0) e_x``, with a constant frame; the table must reproduce
that everywhere, including the last table interval of an alignment whose length is not a
multiple of the table step (there the interpolation once used the nominal step for a shorter
interval and was off by 25 mm).
"""
from __future__ import annotations

import numpy as np
import pytest

from railexu.geometry import Alignment, RailLayout, TrackGeometry
from railexu.vehicle.rigid import RigidRails


@pytest.mark.parametrize("length", [10.0, 10.05, 10.0001])
def test_straight_rails_are_straight_to_the_end(length):
    tg = TrackGeometry(Alignment.straight(0.0, length), RailLayout.iberian())
    rr = RigidRails(tg, ds=0.1)
    assert rr.ds <= 0.1 and rr.s[-1] == pytest.approx(length, abs=1e-12)
    assert np.allclose(np.diff(rr.s), rr.ds, atol=1e-12)      # one step for every interval
    s = np.concatenate([np.linspace(0.0, length, 301), np.linspace(length - 0.15, length, 31)])
    for side in (0, 1):
        p, f, v, w = rr.sections(np.full(s.size, side), s)
        p0 = p[0]
        expect = p0 + np.outer(s - s[0], [1.0, 0.0, 0.0])
        assert np.abs(p - expect).max() < 1e-11
        assert np.abs(f - f[0]).max() < 1e-12
        assert not v.any() and not w.any()
