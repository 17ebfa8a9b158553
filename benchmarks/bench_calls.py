"""Cost of every compiled kernel called from Python in a run, per call and per step.

Usage (from the repository root)::

    python benchmarks/bench_calls.py [--case CASE] [--s-begin S0] [--s-end S1] [--top N]
    python benchmarks/bench_calls.py --compile [--top N]

The first form runs a stretch of a case (default the paper's C1 case, leading wheelset
200 -> 203 m) after a short warm-up run (so that nothing compiles in the timed one), with
every numba dispatcher of ``railexu``'s modules wrapped in a timer. Only the calls made from
Python in the vehicle's thread are timed (a kernel called from another kernel is part of its
caller; the track's background loop is one call that lasts the run). It prints per
kernel the calls per accepted step, the wall time per call [us] (the wrapper's own cost,
about 0.3 us, included) and the number of arrays in its arguments (tuples counted through):
numba unboxes each of them at every call, about 0.2 us an array. The timers start when the
vehicle's user functions are installed (:meth:`railexu.vehicle.adapter.ExudynVehicleAdapter.install`),
so the vehicle's set-up is not counted. Measured in the run, with its cold caches, these
figures show what a change of a call costs where full-run benchmarks
(``benchmarks/bench_cosim.py``) cannot: the machine's speed moves by up to 1.4x within
minutes, a few us a step are below that noise.

``--compile`` instead compiles the kernels of the smoke case's first metre on an empty cache
(a temporary ``NUMBA_CACHE_DIR``, in a subprocess) and prints per kernel its own compile time
(without the kernels it compiles for its callees) and the total, from numba's
``numba:compile`` events.
"""
from __future__ import annotations

import argparse
import collections
import os
import subprocess
import sys
import tempfile
import threading
import time

import numpy as np

__all__ = ["main", "call_costs", "compile_costs"]


def _leaves(a) -> int:
    if isinstance(a, tuple):
        return sum(_leaves(x) for x in a)
    return 1 if isinstance(a, np.ndarray) else 0


def call_costs(case: str, s_begin: float, s_end: float) -> tuple[dict, int]:
    """Per kernel ``(calls, seconds, arrays per call)`` of the run of ``case`` from
    ``s_begin`` to ``s_end`` [m] (module docstring), and the number of accepted steps."""
    from numba.core.registry import CPUDispatcher

    import railexu.cosim.coupler as coupler_mod
    import railexu.vehicle.adapter as adapter_mod
    from railexu.case import load_case
    from railexu.cosim.run import run_case

    warm = load_case(case, {"run.s_begin": s_begin, "run.s_end": s_begin + 0.3})
    run_case(warm, out_dir=None, progress=False)
    stats = collections.defaultdict(lambda: [0, 0.0, 0])

    main_thread = threading.main_thread()

    def wrap(name, d):
        def timed(*a, **k):
            if threading.current_thread() is not main_thread:   # a background loop
                return d(*a, **k)
            t0 = time.perf_counter()
            r = d(*a, **k)
            s = stats[name]
            s[0] += 1
            s[1] += time.perf_counter() - t0
            s[2] = _leaves(a)
            return r
        return timed
    for m in list(sys.modules.values()):
        if m is None or not getattr(m, "__name__", "").startswith("railexu"):
            continue
        for k, v in list(vars(m).items()):
            if isinstance(v, CPUDispatcher):
                setattr(m, k, wrap(f"{m.__name__}.{k}", v))
    install = adapter_mod.ExudynVehicleAdapter.install

    steps = [0]

    def install_and_reset(self):
        install(self)
        stats.clear()
        steps[0] = 0
    adapter_mod.ExudynVehicleAdapter.install = install_and_reset
    on_accept = coupler_mod.Coupler.on_accept

    def counted(self, *a, **k):
        steps[0] += 1
        return on_accept(self, *a, **k)
    coupler_mod.Coupler.on_accept = counted
    run_case(load_case(case, {"run.s_begin": s_begin, "run.s_end": s_end}), out_dir=None,
             progress=False)
    return dict(stats), steps[0]


def compile_costs() -> tuple[dict, float]:
    """Per kernel ``(own seconds, total seconds, compilations)`` of compiling the smoke case's
    first metre on the current cache (run it with an empty ``NUMBA_CACHE_DIR``), and the
    wall time of the run [s]."""
    from numba.core import event

    stack = []
    own = collections.Counter()
    total = collections.Counter()
    count = collections.Counter()

    class _Listener(event.Listener):
        def on_start(self, ev):
            f = ev.data["dispatcher"].py_func
            stack.append([f"{f.__module__}.{f.__qualname__}", time.perf_counter(), 0.0])

        def on_end(self, ev):
            name, t0, child = stack.pop()
            dt = time.perf_counter() - t0
            total[name] += dt
            own[name] += dt - child
            count[name] += 1
            if stack:
                stack[-1][2] += dt
    event.register("numba:compile", _Listener())
    from railexu.case import load_case
    from railexu.cosim.run import run_case
    t0 = time.perf_counter()
    run_case(load_case("smoke", {"run.s_end": 1.0}), out_dir=None, progress=False)
    wall = time.perf_counter() - t0
    return {k: (own[k], total[k], count[k]) for k in own}, wall


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--case", default="paper_C1", help="case file or bundled case name")
    ap.add_argument("--s-begin", type=float, default=200.0, help="leading wheelset start [m]")
    ap.add_argument("--s-end", type=float, default=203.0, help="leading wheelset end [m]")
    ap.add_argument("--top", type=int, default=25, help="kernels listed")
    ap.add_argument("--compile", action="store_true",
                    help="per-kernel compile times on an empty cache instead")
    ap.add_argument("--_compile-worker", action="store_true", help=argparse.SUPPRESS)
    a = ap.parse_args(argv)
    if a._compile_worker:
        costs, wall = compile_costs()
        print(f"{wall:8.2f} s the smoke run's first metre, {sum(c[0] for c in costs.values()):.2f} s "
              f"compiling {len(costs)} functions")
        print("   own [s]  total [s]  compilations  function")
        for k, (o, t, n) in sorted(costs.items(), key=lambda x: -x[1][0])[:a.top]:
            print(f"  {o:8.2f}  {t:9.2f}  {n:12d}  {k}")
        return 0
    if a.compile:
        with tempfile.TemporaryDirectory() as cache:
            env = dict(os.environ, NUMBA_CACHE_DIR=cache)
            return subprocess.call([sys.executable, __file__, "--_compile-worker",
                                    "--top", str(a.top)], env=env)
    stats, n = call_costs(a.case, a.s_begin, a.s_end)
    print(f"{n} accepted steps, {a.case} {a.s_begin:g} -> {a.s_end:g} m")
    print("  calls/step  us/call  arrays  us/step  kernel")
    for k, (c, t, leaves) in sorted(stats.items(), key=lambda x: -x[1][1])[:a.top]:
        print(f"  {c / max(n, 1):10.2f} {t / c * 1e6:8.1f} {leaves:7d} {t / max(n, 1) * 1e6:8.1f}  {k}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
