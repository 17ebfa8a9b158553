"""Moving-window Newmark against Newmark on the whole structure."""
from __future__ import annotations

import numpy as np
import pytest
import scipy.sparse as sp

from railexu._validate import ParameterError
from railexu.fem.solvers import Newmark
from railexu.fem.window import WindowedNewmark


def _chain(n, k=1e6, kg=1e6, m=1.0, c=400.0):
    """Masses on a spring chain, each also on a ground spring-damper (a discrete Winkler beam
    with viscous foundation, damping ratio c / (2 sqrt(kg m)) = 0.2)."""
    main = np.full(n, 2 * k + kg)
    K = sp.diags([main, -k * np.ones(n - 1), -k * np.ones(n - 1)], [0, 1, -1], format="csr")
    M = sp.identity(n, format="csr") * m
    C = sp.identity(n, format="csr") * c
    return M, C, K


def test_full_window_equals_newmark():
    """A window covering every dof reproduces Newmark exactly (same algebra)."""
    M, C, K = _chain(60)
    dt = 1e-4
    full = Newmark(M, C, K, dt)
    win = WindowedNewmark(M, C, K, dt, (0, 60))
    rng = np.random.default_rng(1)
    for _ in range(50):
        f = rng.normal(size=60)
        full.step(f)
        win.step(f)
    np.testing.assert_allclose(win.u, full.u, rtol=1e-10, atol=1e-16)
    np.testing.assert_allclose(win.v, full.v, rtol=1e-10, atol=1e-14)


def test_moving_window_follows_a_moving_load():
    """A load moving along a long damped chain: the moving-window solution matches the
    whole-structure solution near the load (the response decays as exp(-beta x) away from it;
    beta = acosh(1 + kg/2k) = 0.96 per node, so 40 nodes away the static part is e^-38 of the
    peak, and the foundation damping absorbs the waves)."""
    n = 400
    M, C, K = _chain(n)
    dt = 2e-4
    full = Newmark(M, C, K, dt)
    half = 60
    win = WindowedNewmark(M, C, K, dt, (0, 2 * half))
    pos = 60.0
    for step in range(1500):
        pos += 0.15  # nodes per step
        j = int(pos)
        i0 = max(0, j - half)
        if j + 10 > win.window[1] or j - 10 < win.window[0]:
            win.move(i0, min(n, i0 + 2 * half))
        full.step_sparse([j], [1e3])
        win.step_sparse([j], [1e3])
    j = int(pos)
    ref = full.u[j - 10:j + 10]
    err = np.max(np.abs(win.u[j - 10:j + 10] - ref)) / np.max(np.abs(ref))
    assert win.n_moves > 3
    assert err < 1e-4


def test_load_outside_window_is_rejected():
    """A load outside the active window would be lost: error, never silently dropped."""
    M, C, K = _chain(20)
    win = WindowedNewmark(M, C, K, 1e-4, (0, 10))
    with pytest.raises(ParameterError, match="outside the active window"):
        win.step_sparse([15], [1.0])
    with pytest.raises(ParameterError, match="window"):
        win.move(5, 50)


def test_step_sparse_sums_repeated_dof():
    """step_sparse with repeated dof equals step with the dense load vector summed in the test;
    one value per dof is required."""
    M, C, K = _chain(40)
    a = WindowedNewmark(M, C, K, 1e-4, (5, 35))
    b = WindowedNewmark(M, C, K, 1e-4, (5, 35))
    idx = np.array([10, 11, 10, 30, 10])
    val = np.array([1.0, -2.0, 0.5, 3.0, 0.25])
    f = np.zeros(40)
    for i, v in zip(idx, val):
        f[i] += v
    for _ in range(5):
        a.step_sparse(idx, val)
        b.step(f)
    np.testing.assert_allclose(a.u, b.u, rtol=1e-13, atol=0.0)
    with pytest.raises(ParameterError, match="one value per dof"):
        a.step_sparse(idx, val[:3])
