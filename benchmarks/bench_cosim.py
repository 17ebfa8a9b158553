"""Benchmark of the co-simulation step: this checkout against an older commit, in the same run.

Usage (from the repository root)::

    python benchmarks/bench_cosim.py [--old REF] [--case CASE] [--quick] [--json OUT.json]
                                     [--track-end S] [--only new|old] [--out DIR]
                                     [--old-tree DIR]
                                     [--set KEY=VALUE ...]

For the checkout in the working directory ("new") and for the commit ``REF`` ("old", default
``831a8ad``, the main before the co-simulation core), checked out with
``git archive REF | tar -x`` into a temporary folder, the script runs the case (default
``cases/paper_C1.toml``) in a subprocess of the same interpreter with ``PYTHONPATH`` set to
the tree, one after the other, and reports per accepted step:

* ``evals_per_step``: contact evaluations of all wheels per step (Newton iterates + extra);
  ``reused_per_step``: Newton iterates per step that reused the step's last evaluation
  (``summary.json`` ``n_contact_reused``; 0 for trees without the iterate reuse);
* ``us_per_eval``: wall time of one coupling evaluation (state read, kinematics, rail
  sections, the compiled contact, load writes) [us], and ``us_contact_core`` the part spent
  in the contact adapter's compiled call (trees with the evaluation in one compiled call,
  ``railexu.cosim.fused``: that call, which also computes the wheelset states, the
  kinematics and the rail sections);
* ``us_track``: the track's step (``FlexibleRails.advance``; old: ``on_step_accepted``) [us];
  with the step in a background thread (``run.track_step = "background"``) that is the
  vehicle's thread posting it, and ``us_track_wait`` the time that thread waited for it to
  finish (within the evaluations' rail sections; ``summary.json`` ``track_wait_seconds``);
* ``us_record``: recording of the channels (``ChannelRecorder``; old: ``_record``) [us];
* ``us_callbacks``: all user-function time (PreNewtonResidual, PostNewton, PreStep) [us];
* ``solve_seconds``, ``us_solve_step``: Exudyn's ``SolveDynamic`` of the run [s, us/step];
* ``us_exudyn``: ``SolveDynamic`` minus the callbacks [us];
* ``us_step``, ``dynamic_seconds``: the whole step and the dynamic analysis [s]
  (``summary.json`` ``dynamic_seconds``: the dynamic analysis of ``run_case``, which includes
  the vehicle's set-up: static contact approach, curving pre-run, assembly).

Both architectures are timed: the co-simulation core (``railexu.cosim.coupler.Coupler``,
``railexu.vehicle.adapter.ExudynVehicleAdapter``) and the old one
(``railexu.vehicle.coupling.ContactCoupling``). The timers are reset when the vehicle's user
functions are installed, so the static set-up and the curving pre-run are not counted.

``--old-tree DIR`` keeps the old tree in ``DIR`` (exported there when ``DIR`` does not exist)
instead of a temporary folder, so that its kernels are compiled once, not in every run (the
tree is not checked against ``--old``: use a new ``DIR`` for another commit).

``--quick`` runs a short stretch in the curve (leading wheelset 200 -> 206 m) instead of
the whole case; ``--track-end`` overrides ``track.s_end`` to measure the dependence on the
track length; ``--set`` overrides any case key (as ``railexu run --set``); ``--out DIR``
writes the run directories ``DIR/new`` and ``DIR/old`` (``results.npz``, ``summary.json``;
compare them with ``benchmarks/compare_runs.py DIR/old DIR/new``). The table is printed and
the figures are written as JSON (``--json``; by default ``DIR/bench.json`` with ``--out DIR``,
otherwise none).
"""
from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

__all__ = ["main", "worker"]

ROOT = Path(__file__).resolve().parents[1]
OLD_DEFAULT = "831a8ad"


def _wrap_timer(cls, name, acc, key):
    fn = getattr(cls, name)

    def wrapped(self, *a, **k):
        t0 = time.perf_counter()
        try:
            return fn(self, *a, **k)
        finally:
            acc[key] += time.perf_counter() - t0
            acc["n_" + key] += 1
    setattr(cls, name, wrapped)


def _reset_after(cls, name, acc):
    fn = getattr(cls, name)

    def wrapped(self, *a, **k):  # count the dynamic analysis only
        r = fn(self, *a, **k)
        for key in acc:
            acc[key] = 0.0
        return r
    setattr(cls, name, wrapped)


def worker(case_path: str, overrides: dict, out_json: str, out_dir: str | None = None) -> dict:
    """Run one case in this interpreter with timers on the coupling's parts; write JSON.

    Parameters
    ----------
    case_path : str, case file
    overrides : dict, case-key overrides (``load_case``)
    out_json : str, file the figures are written to
    out_dir : str or None, run directory of ``run_case`` (None: nothing written)
    """
    import railexu
    from railexu.case import load_case
    from railexu.cosim import flexible
    from railexu.vehicle import contact_adapter
    import exudyn as exu
    acc = {k: 0.0 for k in ("eval", "n_eval", "core", "n_core", "record", "n_record",
                            "track", "n_track", "cb", "n_cb", "solve", "n_solve")}
    _wrap_timer(exu.MainSystem, "SolveDynamic", acc, "solve")
    _wrap_timer(contact_adapter.RailexuWheelContact, "evaluate", acc, "core")
    try:  # the evaluation in one compiled call: that call is the "core"
        from railexu.cosim.fused import FusedEvaluation
        _wrap_timer(FusedEvaluation, "__call__", acc, "core")
    except ImportError:
        pass
    try:  # the co-simulation core
        from railexu.cosim.coupler import Coupler
        from railexu.cosim.recording import ChannelRecorder
        from railexu.vehicle.adapter import ExudynVehicleAdapter
        _wrap_timer(Coupler, "evaluate", acc, "eval")
        _wrap_timer(ChannelRecorder, "__call__", acc, "record")
        _wrap_timer(flexible.FlexibleRails, "advance", acc, "track")
        for name in ("_pre_newton", "_post_newton", "_pre_step"):
            _wrap_timer(ExudynVehicleAdapter, name, acc, "cb")
        _reset_after(ExudynVehicleAdapter, "install", acc)
    except ImportError:  # the old architecture (vehicle/coupling.py)
        from railexu.vehicle.coupling import ContactCoupling
        _wrap_timer(ContactCoupling, "evaluate", acc, "eval")
        _wrap_timer(ContactCoupling, "_record", acc, "record")
        _wrap_timer(flexible.FlexibleRails, "on_step_accepted", acc, "track")
        for name in ("_pre_newton", "_post_newton", "_pre_step"):
            _wrap_timer(ContactCoupling, name, acc, "cb")
        _reset_after(ContactCoupling, "install", acc)
    from railexu.cosim.run import run_case
    case = load_case(case_path, overrides)
    t0 = time.perf_counter()
    res = run_case(case, out_dir=out_dir, progress=False)
    total = time.perf_counter() - t0
    s = res.summary
    n = max(1, int(s["steps"]))
    dyn = float(s["dynamic_seconds"])
    cb = acc["cb"]
    solve = acc["solve"]
    n_eval = max(1, int(acc["n_eval"]))
    out = {
        "railexu": str(Path(railexu.__file__).parent), "status": s["status"], "steps": n,
        "dynamic_seconds": dyn, "total_seconds": total, "us_step": dyn / n * 1e6,
        "evals_per_step": acc["n_eval"] / n, "us_per_eval": acc["eval"] / n_eval * 1e6,
        "us_contact_core": acc["core"] / max(1, int(acc["n_core"])) * 1e6,
        "us_contact_per_step": acc["eval"] / n * 1e6,
        "us_track": acc["track"] / n * 1e6, "us_record": acc["record"] / n * 1e6,
        "us_track_wait": float(s.get("track_wait_seconds", 0.0)) / n * 1e6,
        "solve_seconds": solve, "us_solve_step": solve / n * 1e6,
        "us_callbacks": cb / n * 1e6, "us_exudyn": (solve - cb) / n * 1e6,
        "n_contact_evaluations": s.get("n_contact_evaluations"),
        "summary_evals_per_step": (s.get("n_contact_evaluations") or 0) / n,
        "reused_per_step": (s.get("n_contact_reused") or 0) / n,
        "n_free_dof": s.get("n_free_dof"),
    }
    Path(out_json).write_text(json.dumps(out, indent=1))
    return out


def _export(ref: str, dest: Path) -> None:
    arch = subprocess.run(["git", "archive", ref], cwd=ROOT, check=True, capture_output=True).stdout
    subprocess.run(["tar", "-x", "-C", str(dest)], input=arch, check=True)


def _run_tree(tree: Path, case: str, overrides: dict, out_dir: str | None) -> dict:
    with tempfile.NamedTemporaryFile(suffix=".json", delete=False) as fh:
        out = fh.name
    env = dict(os.environ, PYTHONPATH=str(tree), MPLBACKEND="Agg")
    code = ("import sys, json; sys.path.insert(0, sys.argv[1]); "
            "from bench_cosim import worker; "
            "worker(sys.argv[2], json.loads(sys.argv[3]), sys.argv[4], "
            "sys.argv[5] if len(sys.argv) > 5 else None)")
    args = [sys.executable, "-c", code, str(ROOT / "benchmarks"), case, json.dumps(overrides), out]
    if out_dir is not None:
        args.append(out_dir)
    subprocess.run(args, cwd=str(tree), env=env, check=True)
    r = json.loads(Path(out).read_text())
    os.unlink(out)
    return r


ROWS = (("dynamic_seconds", "dynamic analysis [s]", "{:.2f}"), ("steps", "steps", "{:d}"),
        ("us_step", "per step [us]", "{:.0f}"),
        ("evals_per_step", "contact evaluations / step", "{:.2f}"),
        ("reused_per_step", "reused Newton iterates / step", "{:.2f}"),
        ("us_per_eval", "per evaluation of all wheels [us]", "{:.1f}"),
        ("us_contact_core", "  of it the compiled contact call [us]", "{:.1f}"),
        ("us_contact_per_step", "contact per step [us]", "{:.0f}"),
        ("us_track", "track step [us]", "{:.0f}"),
        ("us_track_wait", "  track wait (in evaluations) [us]", "{:.1f}"),
        ("us_record", "recording [us]", "{:.0f}"),
        ("solve_seconds", "SolveDynamic [s]", "{:.2f}"),
        ("us_solve_step", "SolveDynamic per step [us]", "{:.0f}"),
        ("us_callbacks", "all callbacks [us]", "{:.0f}"), ("us_exudyn", "Exudyn [us]", "{:.0f}"))


def _table(results: dict) -> str:
    names = list(results)
    lines = [f"{'':34s}" + "".join(f"{n:>14s}" for n in names)]
    for key, label, fmt in ROWS:
        lines.append(f"{label:34s}" + "".join(f"{fmt.format(results[n].get(key, 0.0)):>14s}"
                                               for n in names))
    if len(names) == 2 and results[names[1]]["dynamic_seconds"]:
        lines.append(f"{'ratio new/old (dynamic analysis)':34s}"
                     f"{results[names[0]]['dynamic_seconds'] / results[names[1]]['dynamic_seconds']:>14.3f}")
    return "\n".join(lines)


def _value(text: str):
    try:
        return json.loads(text)
    except json.JSONDecodeError:
        return text


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--old", default=OLD_DEFAULT, help=f"git ref of the old main (default {OLD_DEFAULT})")
    ap.add_argument("--case", default=str(ROOT / "cases" / "paper_C1.toml"))
    ap.add_argument("--quick", action="store_true", help="leading wheelset 200 -> 206 m only")
    ap.add_argument("--track-end", type=float, default=None, help="override track.s_end [m]")
    ap.add_argument("--set", action="append", default=[], metavar="KEY=VALUE",
                    help="override a case key (JSON value), e.g. run.dt=1e-4")
    ap.add_argument("--only", choices=("new", "old"), default=None)
    ap.add_argument("--out", default=None, help="write the run directories OUT/new and OUT/old")
    ap.add_argument("--old-tree", default=None, metavar="DIR",
                    help="keep the old tree in DIR (exported there if DIR does not exist), so "
                         "that its numba cache survives between runs")
    ap.add_argument("--json", default=None,
                    help="write the figures as JSON (default OUT/bench.json with --out, else none)")
    a = ap.parse_args(argv)
    ov = {}
    if a.quick:
        ov.update({"run.s_begin": 200.0, "run.s_end": 206.0})
    if a.track_end is not None:
        ov["track.s_end"] = a.track_end
    for kv in a.set:
        k, _, v = kv.partition("=")
        ov[k.strip()] = _value(v.strip())
    case = str(Path(a.case).resolve())
    out = None if a.out is None else Path(a.out).resolve()
    results = {}
    if a.only in (None, "new"):
        results["new"] = _run_tree(ROOT, case, ov, None if out is None else str(out / "new"))
    if a.only in (None, "old"):
        out_old = None if out is None else str(out / "old")
        if a.old_tree is not None:
            tree = Path(a.old_tree).resolve()
            if not tree.exists():
                tree.mkdir(parents=True)
                _export(a.old, tree)
            r = _run_tree(tree, case, ov, out_old)
        else:
            with tempfile.TemporaryDirectory() as tmp:
                _export(a.old, Path(tmp))
                r = _run_tree(Path(tmp), case, ov, out_old)
        r["ref"] = a.old
        results["old"] = r
    print(f"case {a.case} overrides {ov}")
    print(_table(results))
    path = a.json if a.json is not None else (None if out is None else out / "bench.json")
    if path is not None:
        Path(path).write_text(json.dumps({"case": a.case, "overrides": ov, "results": results},
                                         indent=1))
    return 0


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
