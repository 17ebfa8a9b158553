"""Tests of railexu.fem.assembly and railexu.fem.solvers (Newmark, static, modal)."""
from __future__ import annotations

import math

import numpy as np
import pytest
import scipy.linalg as sla
import scipy.sparse as sp

from railexu._validate import ParameterError
from railexu.fem.assembly import DofMap, assemble, bandwidth, rcm_permutation
from _track_like import track_like_matrices
from railexu.fem.solvers import (TimeIntegrator, Newmark, _FACTORISERS, _factorise, modal,
                                 static_solve, _ldl_backward_core, _ldl_history_part,
                                 _QDLDLFactor)


# ----------------------------------------------------------------------------
# helpers
# ----------------------------------------------------------------------------
def _sdof(m, c, k, dt, n, u0=0.0, v0=0.0, F=None, **kw):
    """Run Newmark on the 1-dof system m a + c v + k u = F(t); return t, u."""
    M, C, K = (sp.csr_matrix([[x]]) for x in (m, c, k))
    nm = Newmark(M, C if c else None, K, dt, **kw)
    f = (lambda t: np.array([F(t)])) if F is not None else (lambda t: np.zeros(1))
    nm.initialise(np.array([u0]), np.array([v0]), f(0.0))
    u = [u0]
    for i in range(1, n + 1):
        nm.step(f(i * dt))
        u.append(nm.u[0])
    return np.arange(n + 1) * dt, np.array(u)


def _spd(n, seed, band=3):
    rng = np.random.default_rng(seed)
    A = sp.diags([rng.uniform(0.1, 1.0, n - abs(o)) * (1 if o == 0 else 0.3) for o in range(-band, band + 1)],
                 list(range(-band, band + 1)))
    A = (A + A.T) * 0.5 + sp.eye(n) * (2 * band + 1) * 0.3
    return sp.csr_matrix(A)


# ----------------------------------------------------------------------------
# assembly and dof map
# ----------------------------------------------------------------------------
def test_assemble_matches_dense_loop():
    """Brute-force reference: dense A[i, j] += Ke[a, b] over every element and entry,
    A = sum_e L_e^T K_e L_e; negative dof indices are dropped."""
    rng = np.random.default_rng(0)
    n_dof, n_el, m = 30, 25, 6
    dofs = rng.integers(-3, n_dof, (n_el, m))
    mats = rng.standard_normal((n_el, m, m))
    A = assemble(n_dof, dofs, mats)
    ref = np.zeros((n_dof, n_dof))
    for e in range(n_el):
        for a in range(m):
            for b in range(m):
                if dofs[e, a] >= 0 and dofs[e, b] >= 0:
                    ref[dofs[e, a], dofs[e, b]] += mats[e, a, b]
    assert sp.isspmatrix_csr(A)
    np.testing.assert_allclose(A.toarray(), ref, atol=1e-13)
    with pytest.raises(ParameterError, match="dof index"):
        assemble(5, [[0, 7]], np.zeros((1, 2, 2)))
    with pytest.raises(ParameterError, match="shape"):
        assemble(5, [[0, 1]], np.zeros((1, 3, 3)))


def test_dofmap_reduce_expand_index():
    """Reference: global dof g = 6*node + k; the free list is the increasing list of
    unfixed g; reduce(A) = A[free][:, free]; expand(reduce_vector(x)) = x with fixed -> 0."""
    dm = DofMap(3, [(0, 0), (0, 1), (2, 5)])
    assert dm.n_free == 15
    assert list(dm.free[:3]) == [2, 3, 4]
    assert dm.index(0, 0) == -1 and dm.index(0, 2) == 0 and dm.index(2, 5) == -1
    nd = dm.node_dofs([0, 2])
    assert nd.shape == (2, 6) and nd[0, 0] == -1 and nd[1, 5] == -1 and nd[1, 0] == 10
    mask = np.zeros((3, 6), bool)
    mask[0, :2] = True
    mask[2, 5] = True
    np.testing.assert_array_equal(DofMap(3, mask).free, dm.free)
    A = sp.csr_matrix(np.arange(18 * 18, dtype=float).reshape(18, 18))
    np.testing.assert_array_equal(dm.reduce(A).toarray(), A.toarray()[np.ix_(dm.free, dm.free)])
    x = np.arange(18.0) + 1
    y = dm.expand(dm.reduce_vector(x))
    assert y[0] == 0 and y[1] == 0 and y[17] == 0
    np.testing.assert_array_equal(y[dm.free], x[dm.free])
    with pytest.raises(ParameterError, match="node"):
        DofMap(3, [(3, 0)])
    with pytest.raises(ParameterError, match="dof"):
        DofMap(3, [(0, 6)])
    with pytest.raises(ParameterError, match="node"):
        dm.index(5, 0)


def test_bandwidth_and_rcm():
    """Reference: half bandwidth max|i-j| of a tridiagonal matrix is 1; a random symmetric
    permutation of it has a larger bandwidth which RCM brings back to 1 (a path graph)."""
    n = 50
    T = sp.diags([np.ones(n - 1), 2 * np.ones(n), np.ones(n - 1)], [-1, 0, 1]).tocsr()
    assert bandwidth(T) == 1
    p = np.random.default_rng(3).permutation(n)
    Tp = T[p][:, p]
    assert bandwidth(Tp) > 1
    q = rcm_permutation(Tp)
    assert bandwidth(Tp[q][:, q]) == 1


# ----------------------------------------------------------------------------
# factorisations, static and modal
# ----------------------------------------------------------------------------
def test_all_factorisers_agree_on_track_like_matrix():
    """Brute-force reference: dense numpy.linalg.solve of K_eff = K + 4/dt^2 M + 2/dt C
    for a small track-like matrix; every factoriser (qdldl, SuperLU x2, banded Cholesky)
    must reproduce it to 1e-9 relative."""
    M, C, K, _ = track_like_matrices(8)
    dt = 1e-4
    A = (K + 4 / dt**2 * M + 2 / dt * C).tocsc()
    b = np.random.default_rng(2).standard_normal(A.shape[0])
    ref = np.linalg.solve(A.toarray(), b)
    for name in list(_FACTORISERS) + ["auto", "dense"]:
        x = _factorise(A, name).solve(b)
        assert np.linalg.norm(x - ref) <= 1e-9 * np.linalg.norm(ref), name
    with pytest.raises(ParameterError, match="solver method"):
        _factorise(A, "magic")


@pytest.mark.parametrize("n", [40, 500])
def test_static_solve_matches_dense(n):
    """Reference: numpy.linalg.solve(K, f) for a banded SPD K (dense path n=40,
    sparse LDL^T path n=500); also a 2-column right-hand side."""
    K = _spd(n, n)
    f = np.random.default_rng(1).standard_normal((n, 2))
    ref = np.linalg.solve(K.toarray(), f)
    np.testing.assert_allclose(static_solve(K, f), ref, rtol=1e-10, atol=1e-12)
    np.testing.assert_allclose(static_solve(K, f[:, 0]), ref[:, 0], rtol=1e-10, atol=1e-12)
    with pytest.raises(ParameterError, match="load length"):
        static_solve(K, np.zeros(n + 1))


@pytest.mark.filterwarnings("ignore::scipy.linalg.LinAlgWarning")
def test_static_solve_singular_raises():
    """Reference: a free spring between two masses, K = k [[1,-1],[-1,1]], is singular
    (rigid-body mode); the solver must say so rather than return garbage."""
    K = sp.csr_matrix(np.array([[1.0, -1.0], [-1.0, 1.0]]))
    with pytest.raises((ParameterError, np.linalg.LinAlgError, RuntimeError)):
        static_solve(K, np.array([1.0, 0.0]))


@pytest.mark.parametrize("n", [30, 600])
def test_modal_matches_dense_eigh(n):
    """Reference: scipy.linalg.eigh(K, M) (dense generalised symmetric eigenproblem);
    f = sqrt(lambda)/(2 pi); shapes are M-orthonormal (phi^T M phi = I) and satisfy
    K phi = lambda M phi."""
    K = _spd(n, 7) * 1e6
    rng = np.random.default_rng(5)
    M = sp.diags(rng.uniform(1.0, 2.0, n)).tocsr()
    lam = sla.eigh(K.toarray(), M.toarray(), eigvals_only=True)[:6]
    f, phi = modal(K, M, 6)
    np.testing.assert_allclose(f, np.sqrt(lam) / (2 * math.pi), rtol=1e-9)
    assert np.all(np.diff(f) >= 0)
    np.testing.assert_allclose(phi.T @ (M @ phi), np.eye(6), atol=1e-8)
    w2 = (2 * math.pi * f) ** 2
    R = K @ phi - (M @ phi) * w2
    assert np.linalg.norm(R) <= 1e-8 * np.linalg.norm(K @ phi)
    with pytest.raises(ParameterError, match="n_modes"):
        modal(K, M, n)


def test_modal_free_chain_has_rigid_mode():
    """Reference: free-free chain of n equal masses m and springs k has
    w_j = 2 sqrt(k/m) sin(j pi / (2 n)), j = 0..n-1 (j = 0 rigid-body mode);
    the default negative shift must handle the singular K (sparse path, n = 800)."""
    n, k, m = 800, 1e6, 2.0
    main = np.full(n, 2 * k)
    main[[0, -1]] = k
    K = sp.diags([np.full(n - 1, -k), main, np.full(n - 1, -k)], [-1, 0, 1]).tocsr()
    M = sp.eye(n, format="csr") * m
    f, _ = modal(K, M, 5)
    j = np.arange(5)
    ref = 2 * math.sqrt(k / m) * np.sin(j * math.pi / (2 * n)) / (2 * math.pi)
    assert abs(f[0]) < 1e-3 * ref[1]
    np.testing.assert_allclose(f[1:], ref[1:], rtol=1e-8)


# ----------------------------------------------------------------------------
# Newmark
# ----------------------------------------------------------------------------
def test_newmark_is_a_time_integrator_and_validates():
    """Interface check (contract): Newmark satisfies the TimeIntegrator protocol; bad
    dt, gamma, beta and shapes are rejected with a ParameterError naming the field."""
    M = sp.eye(2, format="csr")
    nm = Newmark(M, None, M, 0.1)
    assert isinstance(nm, TimeIntegrator)
    for kw, name in [(dict(dt=0.0), "dt"), (dict(dt=float("nan")), "dt"), (dict(dt=-1.0), "dt"),
                     (dict(dt=0.1, gamma=0.4), "gamma"), (dict(dt=0.1, beta=0.0), "beta"),
                     (dict(dt=0.1, beta=0.7), "beta")]:
        with pytest.raises(ParameterError, match=name):
            Newmark(M, None, M, **kw)
    with pytest.raises(ParameterError, match="M shape"):
        Newmark(sp.eye(3), None, M, 0.1)
    with pytest.raises(ParameterError, match="u0"):
        nm.initialise(np.zeros(3), None, None)


def test_newmark_sdof_undamped_exact_discrete_solution():
    """Reference: average-acceleration Newmark = trapezoidal rule on y' = A y; for
    m u'' + k u = 0 it maps z = u + i v/w by the Cayley factor (1 - i w h/2)/(1 + i w h/2)
    = exp(-i w~ h), so exactly u_n = u0 cos(w~ t_n) + (v0/w) sin(w~ t_n) with
    w~ h = 2 atan(w h / 2) (period elongation, Hughes 1987 sec. 9.3)."""
    m, k = 2.0, 800.0
    w = math.sqrt(k / m)
    h = 0.02
    u0, v0 = 0.01, -0.3
    t, u = _sdof(m, 0.0, k, h, 500, u0, v0)
    wt = 2 * math.atan(w * h / 2) / h
    ref = u0 * np.cos(wt * t) + v0 / w * np.sin(wt * t)
    np.testing.assert_allclose(u, ref, atol=1e-12 * abs(u0) + 1e-14)
    # the continuous solution differs only by the phase drift (w - w~) t:
    # |u - u_cont| <= amp |w - w~| t, amp = sqrt(u0^2 + (v0/w)^2)
    cont = u0 * np.cos(w * t) + v0 / w * np.sin(w * t)
    amp = math.hypot(u0, v0 / w)
    assert np.all(np.abs(u - cont) <= amp * abs(w - wt) * t * 1.0001 + 1e-14)
    assert np.max(np.abs(u - cont)) > 1e-3 * amp


def test_newmark_sdof_damped_exact_discrete_solution():
    """Reference: for m u'' + c u' + k u = 0 the trapezoidal rule gives
    y_{n+1} = T y_n, T = (I - h A/2)^-1 (I + h A/2), A = [[0, 1], [-k/m, -c/m]],
    y = (u, v): u_n is the first entry of T^n y_0 (closed-form discrete solution). The
    continuous solution e^{-z w t}(u0 cos wd t + (v0 + z w u0)/wd sin wd t) is approached
    with an error that shrinks ~4x when h halves."""
    m, c, k = 1.0, 4.0, 2500.0
    u0, v0 = 0.02, 0.0
    A = np.array([[0.0, 1.0], [-k / m, -c / m]])
    w = math.sqrt(k / m)
    z = c / (2 * m * w)
    wd = w * math.sqrt(1 - z**2)
    errs = []
    for h in (0.004, 0.002):
        n = int(round(0.8 / h))
        t, u = _sdof(m, c, k, h, n, u0, v0)
        T = np.linalg.solve(np.eye(2) - h * A / 2, np.eye(2) + h * A / 2)
        y = np.array([u0, v0])
        ref = []
        for _ in range(n + 1):
            ref.append(y[0])
            y = T @ y
        np.testing.assert_allclose(u, ref, atol=1e-13)
        cont = np.exp(-z * w * t) * (u0 * np.cos(wd * t) + (v0 + z * w * u0) / wd * np.sin(wd * t))
        errs.append(np.max(np.abs(u - cont)))
    assert 3.5 < errs[0] / errs[1] < 4.5


def test_newmark_step_load_exact_discrete_solution():
    """Reference: a step load F applied at t = 0 on a body at rest (f0 = F, a0 = F/m):
    u - F/k obeys free vibration from u0 - F/k = -F/k, so exactly
    u_n = (F/k) (1 - cos(w~ t_n)), w~ h = 2 atan(w h/2)."""
    m, k, F = 5.0, 2e4, 100.0
    w = math.sqrt(k / m)
    h = 0.005
    t, u = _sdof(m, 0.0, k, h, 400, F=lambda t: F)
    wt = 2 * math.atan(w * h / 2) / h
    np.testing.assert_allclose(u, F / k * (1 - np.cos(wt * t)), atol=1e-13)


def test_newmark_second_order_convergence():
    """Reference: closed-form response of m u'' + c u' + k u = F sin(W t), u(0) = v(0) = 0:
    u = a sin Wt + b cos Wt + e^{-z w t}(C1 cos wd t + C2 sin wd t) with
    [[k - m W^2, -c W], [c W, k - m W^2]] [a, b] = [F, 0], C1 = -b,
    C2 = (-a W + z w C1)/wd. Max error over t in [0, 1] s for h, h/2, h/4, h/8;
    fitted order log2(e_h/e_h/2) must be 2 +- 0.15 (Newmark gamma=1/2, beta=1/4)."""
    m, c, k, F, W = 1.0, 1.5, 400.0, 10.0, 13.0
    w = math.sqrt(k / m)
    z = c / (2 * m * w)
    wd = w * math.sqrt(1 - z**2)
    a, b = np.linalg.solve([[k - m * W**2, -c * W], [c * W, k - m * W**2]], [F, 0.0])
    C1 = -b
    C2 = (-a * W + z * w * C1) / wd

    def exact(t):
        return a * np.sin(W * t) + b * np.cos(W * t) + np.exp(-z * w * t) * (
            C1 * np.cos(wd * t) + C2 * np.sin(wd * t))

    hs = 0.01 / 2.0 ** np.arange(4)
    errs = []
    for h in hs:
        n = int(round(1.0 / h))
        t, u = _sdof(m, c, k, h, n, F=lambda t: F * math.sin(W * t))
        errs.append(np.max(np.abs(u - exact(t))))
    p = np.polyfit(np.log(hs), np.log(errs), 1)[0]
    assert abs(p - 2.0) < 0.15, (p, errs)


def test_newmark_energy_conservation_multidof():
    """Reference: for gamma = 1/2, beta = 1/4, no damping and no load the Newmark
    scheme conserves E = v^T M v/2 + u^T K u/2 exactly (Hughes 1987, sec. 9.3.3);
    10,000 steps of a 40-dof random SPD system must keep E to 1e-10 relative."""
    n = 40
    rng = np.random.default_rng(11)
    B = rng.standard_normal((n, n))
    K = sp.csr_matrix(B @ B.T + n * np.eye(n)) * 1e4
    Mq = rng.standard_normal((n, n)) * 0.1
    M = sp.csr_matrix(Mq @ Mq.T + np.eye(n))
    nm = Newmark(M, None, K, 1e-3)
    nm.initialise(rng.standard_normal(n) * 1e-3, rng.standard_normal(n) * 1e-2, np.zeros(n))
    E0 = sum(nm.energy())
    Emax = 0.0
    for _ in range(10_000):
        nm.step(None)
        Emax = max(Emax, abs(sum(nm.energy()) - E0))
    assert Emax / E0 < 1e-10
    assert nm.n_steps == 10_000 and abs(nm.t - 10.0) < 1e-9


def test_newmark_step_sparse_equals_step():
    """Reference: step_sparse(idx, values) must equal step(f) with f[idx] += values
    (repeated indices summed)."""
    M, C, K, _ = track_like_matrices(6)
    n = K.shape[0]
    a = Newmark(M, C, K, 1e-4)
    b = Newmark(M, C, K, 1e-4)
    for nm in (a, b):
        nm.initialise(None, None, None)
    idx = np.array([3, 10, 10, n - 1])
    val = np.array([1e3, -2e3, 5e2, 7e2])
    f = np.zeros(n)
    np.add.at(f, idx, val)
    for _ in range(5):
        a.step(f)
        b.step_sparse(idx, val)
    # the load enters the two ways at different places of the solve (linearity): round-off
    np.testing.assert_allclose(a.u, b.u, rtol=1e-12, atol=1e-12 * np.abs(a.u).max())
    np.testing.assert_allclose(a.v, b.v, rtol=1e-12, atol=1e-12 * np.abs(a.v).max())


def test_history_in_parts_equals_the_whole():
    """The step's history cut into parts (a background thread serves other jobs between
    them) runs the same operations in the same order: bit for bit the history of one part
    per pass; and its solve against numpy's dense solve of the effective load."""
    M, C, K, _ = track_like_matrices(6)
    n = K.shape[0]
    nm = Newmark(M, C, K, 1e-4)
    assert isinstance(nm._factor, _QDLDLFactor)
    rng = np.random.default_rng(4)
    u, v, a, base = (rng.normal(size=n) for _ in range(4))
    fac = nm._factor
    out = {}
    for chunks in (1, 3, 24, n + 5):       # more chunks than rows: empty chunks
        h, y, w1, w2 = np.zeros(n), np.zeros(n), np.zeros(n), np.zeros(n)
        k, parts = 0, 0
        while k >= 0:
            k = _ldl_history_part(*nm._mc, *fac._f[:3], fac._f[4], nm.c, u, v, a, base, w1, w2,
                                  h, y, k, chunks)
            parts += 1
        assert parts == 2 * chunks + 2
        out[chunks] = (h, y)
    for chunks, (h, y) in out.items():
        assert h.tobytes() == out[1][0].tobytes() and y.tobytes() == out[1][1].tobytes(), chunks
    c = nm.c
    Md, Cd = M.toarray(), C.toarray()
    h_ref = base + Md @ (c[0] * u + c[2] * v + c[3] * a) + Cd @ (c[1] * u + c[4] * v + c[5] * a)
    np.testing.assert_allclose(out[24][0], h_ref, rtol=1e-11, atol=1e-11 * np.abs(h_ref).max())
    # the forward solve made y: the rest of the solve (D^-1, backward) gives K_eff^-1 h
    y = out[24][1].copy()
    u_new = np.empty(n)
    Lp, Li, Lx, d_inv, perm = fac._f[:5]
    _ldl_backward_core(Lp, Li, Lx, d_inv, y)
    u_new[perm] = y
    K_eff = (K + c[0] * M + c[1] * C).toarray()
    np.testing.assert_allclose(u_new, np.linalg.solve(K_eff, h_ref), rtol=1e-9,
                               atol=1e-9 * np.abs(u_new).max())


@pytest.mark.parametrize("gamma, beta, symmetric", [(0.5, 0.25, True), (0.6, 0.3025, True),
                                                    (0.5, 0.25, False)])
def test_newmark_step_against_dense_brute_force(gamma, beta, symmetric):
    """Reference: the Newmark step written out densely in the test (numpy solve of
    ``(K + a0 M + a1 C) u1 = f + M (a0 u + a2 v + a3 a) + C (a1 u + a4 v + a5 a)``, the
    textbook coefficients of Newmark's method, Bathe, Finite Element Procedures, 9.2.4), on
    matrices whose patterns differ (C has entries where M has none and one entry where
    M + C cancels: the compiled one-pass effective load must keep it). Symmetric M and C use
    the effective load's upper-triangle pass; a C with one entry off its mirror image the pass
    over the whole pattern."""
    M, C, K, _ = track_like_matrices(5)
    n = K.shape[0]
    C = sp.lil_matrix(C)
    C[0, n - 1] = C[n - 1, 0] = 3.0
    M = sp.lil_matrix(M)
    C[2, 3] = C[3, 2] = -float(M[2, 3]) if M[2, 3] != 0 else 1.0
    if not symmetric:
        C[1, 4] = float(C[1, 4]) + 5.0
    M, C = sp.csr_matrix(M), sp.csr_matrix(C)
    dt = 2e-4
    nm = Newmark(M, C, K, dt, gamma=gamma, beta=beta)
    assert nm._mc[-1] is symmetric     # the upper-triangle pass (mirror) on symmetric M, C
    rng = np.random.default_rng(7)
    u, v, acc = (rng.standard_normal(n) * s for s in (1e-4, 1e-2, 1.0))
    nm.initialise(u, v, None, a0=acc)
    a0, a1 = 1 / (beta * dt**2), gamma / (beta * dt)
    a2, a3 = 1 / (beta * dt), 1 / (2 * beta) - 1
    a4, a5 = gamma / beta - 1, dt / 2 * (gamma / beta - 2)
    Md, Cd, Kd = M.toarray(), C.toarray(), K.toarray()
    for _ in range(3):
        f = rng.standard_normal(n) * 1e3
        rhs = f + Md @ (a0 * u + a2 * v + a3 * acc) + Cd @ (a1 * u + a4 * v + a5 * acc)
        u1 = np.linalg.solve(Kd + a0 * Md + a1 * Cd, rhs)
        a_1 = a0 * (u1 - u) - a2 * v - a3 * acc
        v1 = v + dt * ((1 - gamma) * acc + gamma * a_1)
        np.testing.assert_allclose(nm.effective_load(f), rhs, rtol=1e-10,
                                   atol=1e-13 * np.abs(Md @ (a0 * u)).max())
        nm.step(f)
        np.testing.assert_allclose(nm.u, u1, rtol=1e-9, atol=1e-9 * np.abs(u1).max())
        np.testing.assert_allclose(nm.v, v1, rtol=1e-9, atol=1e-9 * np.abs(v1).max())
        u, v, acc = u1, v1, a_1


def test_newmark_initial_acceleration_with_massless_dof():
    """Reference: M a0 = f0 - C v0 - K u0 on the dof with mass; a 2-dof system where dof 1
    is massless: a0[0] = (f0 - K u0)[0] / m, a0[1] = 0 (quasi-static dof). The time history
    of the massive dof must then match the statically condensed 1-dof system
    k_c = k11 - k12^2/k22 (exact discrete solution u0 cos(w~ t), w~ h = 2 atan(w h/2))."""
    m = 3.0
    Kd = np.array([[3000.0, -1000.0], [-1000.0, 1000.0]])
    M = sp.csr_matrix(np.diag([m, 0.0]))
    K = sp.csr_matrix(Kd)
    h = 0.01
    nm = Newmark(M, None, K, h)
    kc = Kd[0, 0] - Kd[0, 1] ** 2 / Kd[1, 1]
    u0 = np.array([0.01, 0.01 * 1000.0 / 1000.0])   # massless dof in static equilibrium
    nm.initialise(u0, None, None)
    np.testing.assert_allclose(nm.a, [-(Kd @ u0)[0] / m, 0.0])
    w = math.sqrt(kc / m)
    wt = 2 * math.atan(w * h / 2) / h
    us = []
    for _ in range(200):
        nm.step(None)
        us.append(nm.u[0])
    t = h * np.arange(1, 201)
    np.testing.assert_allclose(us, 0.01 * np.cos(wt * t), atol=1e-12)


def test_modal_massless_dof_condensed():
    """Reference: static (Guyan) condensation is exact for massless dof: chain
    ground -k- m1 -k- (massless) -k- m2 with the middle dof condensed gives
    K_c = [[k + k/2, -k/2], [-k/2, k/2]] on (m1, m2); dense eigh(K_c, diag(m1, m2))."""
    k, m1, m2 = 1e4, 2.0, 3.0
    K = sp.csr_matrix(np.array([[2 * k, -k, 0.0], [-k, 2 * k, -k], [0.0, -k, k]]))
    M = sp.csr_matrix(np.diag([m1, 0.0, m2]))
    Kc = np.array([[1.5 * k, -0.5 * k], [-0.5 * k, 0.5 * k]])
    lam = sla.eigh(Kc, np.diag([m1, m2]), eigvals_only=True)
    f, phi = modal(K, M, 2)
    np.testing.assert_allclose(f, np.sqrt(lam) / (2 * math.pi), rtol=1e-12)
    np.testing.assert_allclose(K @ phi[:, 0], (M @ phi[:, 0]) * (2 * math.pi * f[0]) ** 2,
                               atol=1e-8 * k)


def test_auto_factorisation_falls_back_on_indefinite():
    """Reference: numpy.linalg.solve of a symmetric indefinite matrix with zero diagonal
    (blocks [[0, 1], [1, 0]] plus weak coupling, n = 400): LDL^T without pivoting cannot
    factor it, the "auto" choice must fall back to pivoting LU and still solve it."""
    n = 400
    A = sp.lil_matrix((n, n))
    for i in range(0, n, 2):
        A[i, i + 1] = A[i + 1, i] = 1.0
        if i + 2 < n:
            A[i, i + 2] = A[i + 2, i] = 0.1
    A = A.tocsc()
    b = np.random.default_rng(4).standard_normal(n)
    F = _factorise(A, "auto")
    assert F.method.startswith("splu")
    np.testing.assert_allclose(F.solve(b), np.linalg.solve(A.toarray(), b), rtol=1e-9, atol=1e-12)


def test_newmark_state_arrays_not_modified_in_place():
    """Reference: contract — after step(), arrays previously read from nm.u / nm.v / nm.a
    still hold the previous state (callers keep them for extrapolation)."""
    M = sp.eye(3, format="csr")
    nm = Newmark(M, 0.1 * M, 100.0 * M, 0.01)
    nm.initialise(np.ones(3), None, None)
    u_old, v_old, a_old = nm.u, nm.v, nm.a
    keep = (u_old.copy(), v_old.copy(), a_old.copy())
    nm.step(np.zeros(3))
    for x, y in zip((u_old, v_old, a_old), keep):
        np.testing.assert_array_equal(x, y)
    assert not np.allclose(nm.u, u_old)
