"""Reproducibility: two runs of the same case give bit-identical ``results.npz`` channels.

Reference: the run itself, repeated (nothing in a run may depend on the wall clock, on hash
ordering or on uninitialised memory). The comparison is of the raw bytes of every channel
array (``tobytes``), so even a difference in the last bit or in the sign of a zero fails.
"""
from __future__ import annotations

import numpy as np

from railexu.case import load_case
from railexu.cosim import run_case
from railexu.results import load_results

#: about 0.2 s of travel at 110 km/h on the smoke case's flexible C1 track
OVERRIDES = {"run.s_end": "6.0"}


def test_two_runs_are_bit_identical(tmp_path):
    case = load_case("smoke", overrides=OVERRIDES)
    dirs = [tmp_path / "a", tmp_path / "b"]
    for d in dirs:
        run_case(case, d, progress=False)
    a, b = (load_results(d) for d in dirs)
    assert a.summary["status"] == b.summary["status"] == "completed"
    assert sorted(a.channels) == sorted(b.channels)
    assert a.n_samples > 500
    for k in a.channels:
        x, y = np.asarray(a[k]), np.asarray(b[k])
        assert x.dtype == y.dtype and x.shape == y.shape, k
        assert x.tobytes() == y.tobytes(), f"channel {k} differs between two runs"


def test_track_step_in_background_is_bit_identical_to_inline():
    """``run.track_step = "background"`` (the default) runs the same compiled track step in a
    thread of its own: every channel equals the run with the step in place, bit for bit."""
    res = {}
    for mode in ("background", "inline"):
        case = load_case("smoke", overrides={**OVERRIDES, "run.track_step": mode})
        res[mode] = run_case(case, None, progress=False)
        assert res[mode].summary["status"] == "completed"
        assert res[mode].summary["track_step"] == mode
    a, b = res["background"], res["inline"]
    assert a.summary["track_wait_seconds"] > 0.0 and b.summary["track_wait_seconds"] == 0.0
    for k in a.channels:
        x, y = np.asarray(a[k]), np.asarray(b[k])
        assert x.tobytes() == y.tobytes(), f"channel {k} differs between background and inline"
