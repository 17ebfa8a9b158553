"""Compare paper-case runs of two checkouts: curve-window means, RMS above 10 Hz, contact points.

Usage (from the repository root)::

    python benchmarks/compare_runs.py [--bands] OLD_RUN_DIR NEW_RUN_DIR [...pairs]

Prints, for the leading right (outer) wheel, the curve-window means of Q, Y,
y_ws1 and aoa_ws1, the RMS of Q and Y above 10 Hz (railexu.analysis.report
.run_metrics), and, where the run recorded them, how many samples have two or
more contact points on a wheel and where (s of the leading wheelset).

``--bands`` adds, for Q and Y of the curve window, the RMS in the bands 10-100, 100-300,
300-600, 600-1200 Hz and above 1200 Hz (Welch PSD, 1 s segments: railexu.analysis.spectra
``welch_psd`` and ``band_rms``): where in frequency a difference between two runs lies (a
time-step study, say).
"""
from __future__ import annotations

import sys

import numpy as np

from railexu.analysis.report import run_metrics
from railexu.analysis.spectra import band_rms, sample_rate, welch_psd
from railexu.results import load_results

#: frequency bands of ``--bands`` [Hz] (the last one ends at the Nyquist frequency)
BANDS = ((10.0, 100.0), (100.0, 300.0), (300.0, 600.0), (600.0, 1200.0), (1200.0, None))


def figures(path):
    r = load_results(path)
    m = run_metrics(r)
    cw = next(w["name"] for w in m.windows if w["kind"] == "curve")
    sw = next(w["name"] for w in m.windows if w["kind"] == "straight")
    out = {"Q": m.mean[cw]["Q"], "Y": m.mean[cw]["Y"], "y_ws1": m.mean[cw]["y"],
           "aoa_ws1": m.mean[cw]["aoa"], "rmsQ10": m.hf_rms[cw]["Q"],
           "rmsY10": m.hf_rms[cw]["Y"], "rmsY10_straight": m.hf_rms[sw]["Y"]}
    w = next(w for w in m.windows if w["kind"] == "curve")
    sel = r.window(w["s_lo"], w["s_hi"])
    fs = sample_rate(r["time"])
    for ch in ("Q", "Y"):
        psd = welch_psd(r[f"{ch}_ws1_right"][sel], fs)
        out[f"bands{ch}"] = [band_rms(psd, lo, fs / 2 if hi is None else hi) for lo, hi in BANDS]
    names = [k for k in r.channels if k.startswith("ncp_")]
    if names:
        s = r["s_ws1"]
        multi = {k: s[np.asarray(r[k]) >= 2] for k in names}
        out["two_point"] = {k: (int(v.size), (round(float(v.min()), 1), round(float(v.max()), 1)))
                            for k, v in multi.items() if v.size}
        out["samples"] = int(s.size)
    return out


def main(argv):
    bands = "--bands" in argv
    argv = [a for a in argv if a != "--bands"]
    for old, new in zip(argv[0::2], argv[1::2]):
        a, b = figures(old), figures(new)
        print(f"{old} -> {new}")
        for k in ("Q", "Y", "y_ws1", "aoa_ws1", "rmsQ10", "rmsY10", "rmsY10_straight"):
            rel = (b[k] - a[k]) / abs(a[k]) * 100 if a[k] else float("nan")
            print(f"  {k:>16s}: {a[k]: .6g} -> {b[k]: .6g} ({rel:+.2f} %)")
        if bands:
            lab = ", ".join(f"{lo:g}-{hi:g}" if hi else f">{lo:g}" for lo, hi in BANDS)
            print(f"  RMS in the bands {lab} Hz of the curve window [N]:")
            for ch in ("Q", "Y"):
                print(f"  {ch:>16s}: " + "  ".join(f"{x:7.1f} -> {y:7.1f}" for x, y in
                                                   zip(a[f"bands{ch}"], b[f"bands{ch}"])))
        if "two_point" in b:
            print(f"  two or more contact points (samples of {b['samples']}, s_ws1 range [m]):")
            for k, v in b["two_point"].items():
                print(f"    {k}: {v}")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
