"""Steps in a background thread: the worker, the window integrator's background steps.

References: sums computed in the test with numpy (the worker's jobs); a dense Newmark
(average acceleration) written in the test with numpy's dense solve (the integrator's
background steps); the same steps run in place, compared bit for bit.
"""
from __future__ import annotations

import threading
import time

import numba
import numpy as np
import pytest
import scipy.sparse as sp

from railexu.fem import background as bgmod
from railexu.fem.background import DONE, POSTED, BackgroundWorker, idle_or_exit, load_acquire, store_release
from railexu.fem.window import WindowedNewmark


@numba.njit(nogil=True)
def _sum_loop(ctl, max_idle, data, out):
    """Job k: out[0] = k * sum(data), summed in index order."""
    done = load_acquire(ctl, DONE)
    idle = 0
    while True:
        if load_acquire(ctl, POSTED) != done:
            s = 0.0
            for i in range(data.size):
                s += data[i]
            out[0] = s * (done + 1)
            done += 1
            store_release(ctl, DONE, done)
            idle = 0
        else:
            idle += 1
            r = idle_or_exit(ctl, idle, max_idle)
            if r >= 0:
                return r


def test_worker_jobs_see_the_inputs_and_publish_the_results():
    rng = np.random.default_rng(3)
    data = np.empty(5000)
    out = np.zeros(1)
    w = BackgroundWorker(_sum_loop, (data, out), name="test-worker")
    try:
        for k in range(1, 301):
            data[:] = rng.normal(size=data.size)   # new inputs before every post
            w.post()
            w.wait()
            assert not w.busy
            expect = k * float(np.sum(data))
            assert out[0] == pytest.approx(expect, rel=1e-12, abs=1e-9), k
    finally:
        w.close()
    assert not w._thread.is_alive()
    big = BackgroundWorker(_sum_loop, (np.ones(20_000_000), out))   # a job of some 20 ms
    try:
        big.post()
        with pytest.raises(RuntimeError, match="has not finished"):
            big.post()     # a second post before the wait: refused
        big.wait()
        assert out[0] == 2e7
    finally:
        big.close()


def test_an_idle_worker_sleeps_and_wakes_on_the_next_post(monkeypatch):
    """After MAX_IDLE empty polls the kernel returns and the thread blocks; a post wakes it.
    The caller's wait releases the GIL, so the woken thread can take it (a wait that held it
    stalled for the whole spin limit)."""
    monkeypatch.setattr(bgmod, "MAX_IDLE", 1000)
    data = np.arange(10.0)
    out = np.zeros(1)
    w = BackgroundWorker(_sum_loop, (data, out))
    try:
        for k in range(1, 21):
            time.sleep(0.005)              # far longer than 1000 polls: the worker sleeps
            t0 = time.perf_counter()
            w.post()
            w.wait()
            assert time.perf_counter() - t0 < 0.25, f"job {k} waited for the spin limit"
            assert out[0] == 45.0 * k
    finally:
        w.close()
    assert threading.active_count() >= 1


def _chain(n, k=1e6, kg=1e6, m=1.0, c=400.0):
    main = np.full(n, 2 * k + kg)
    K = sp.diags([main, -k * np.ones(n - 1), -k * np.ones(n - 1)], [0, 1, -1], format="csr")
    M = sp.identity(n, format="csr") * m
    C = sp.identity(n, format="csr") * c
    return M, C, K


def _dense_newmark(M, C, K, dt, loads):
    """Average-acceleration Newmark (gamma = 1/2, beta = 1/4) from rest, dense, in the test."""
    M, C, K = (np.asarray(A.todense()) for A in (M, C, K))
    n = M.shape[0]
    u, v, a = np.zeros(n), np.zeros(n), np.zeros(n)
    b, g = 0.25, 0.5
    Keff = K + M / (b * dt * dt) + C * g / (b * dt)
    for f in loads:
        rhs = (f + M @ (u / (b * dt * dt) + v / (b * dt) + (0.5 / b - 1.0) * a)
               + C @ (u * g / (b * dt) + (g / b - 1.0) * v + dt * (0.5 * g / b - 1.0) * a))
        un = np.linalg.solve(Keff, rhs)
        an = (un - u) / (b * dt * dt) - v / (b * dt) - (0.5 / b - 1.0) * a
        v = v + dt * ((1.0 - g) * a + g * an)
        u, a = un, an
    return u, v


def test_background_steps_against_a_dense_newmark():
    n, dt = 50, 1e-4
    M, C, K = _chain(n)
    rng = np.random.default_rng(7)
    loads = []
    win = WindowedNewmark(M, C, K, dt, (0, n), solver="qdldl")
    assert win.factor_method == "qdldl"
    for _ in range(40):
        idx = rng.integers(0, n, size=4)
        val = rng.normal(size=4)
        f = np.zeros(n)
        np.add.at(f, idx, val)
        loads.append(f)
        win.step_sparse(idx, val, wait=False)
    u_ref, v_ref = _dense_newmark(M, C, K, dt, loads)
    np.testing.assert_allclose(win.u, u_ref, rtol=1e-9, atol=1e-9 * np.abs(u_ref).max())
    np.testing.assert_allclose(win.v, v_ref, rtol=1e-9, atol=1e-9 * np.abs(v_ref).max())
    assert win.n_steps == 40 and win.t == pytest.approx(40 * dt)
    win.close()


def test_background_steps_are_bit_identical_to_steps_in_place():
    """A load moving along the chain, the window moved twice, reads of the state between the
    steps and a switch back to steps in place."""
    n, dt = 120, 1e-4
    M, C, K = _chain(n)
    a = WindowedNewmark(M, C, K, dt, (0, 50), solver="qdldl")
    b = WindowedNewmark(M, C, K, dt, (0, 50), solver="qdldl")
    assert a.factor_method == "qdldl"
    for k in range(90):
        node = 10 + k
        idx = np.array([node, node + 1])
        val = np.array([-1e3, -5e2])
        if node + 12 > a.window[1]:
            for w in (a, b):
                w.move(node - 10, min(n, node + 40))
        a.step_sparse(idx, val, wait=(k % 30 == 29))   # now and then a step in place
        b.step_sparse(idx, val)
        if k % 7 == 0:
            assert a.u.tobytes() == b.u.tobytes(), k
    for x, y in ((a.u, b.u), (a.v, b.v), (a.a, b.a)):
        assert x.tobytes() == y.tobytes()
    assert a.n_moves == b.n_moves >= 3 and a.n_steps == b.n_steps   # the initial window and the moves
    a.close()
    a.step_sparse(idx, val)      # after close: in place again, from the handed-back state
    b.step_sparse(idx, val)
    assert a.u.tobytes() == b.u.tobytes()
