"""The wheels' contact shared between the vehicle's thread and the track's background thread.

References: a brute-force count written in the test (every work item claimed exactly once by
two threads racing on the atomic counter); the contact of the same wheels evaluated in one
thread by :func:`railexu.contact.forces.evaluate_wheels_core`, compared bit for bit (the
contact itself is validated against closed forms and an exact contact solver in the contact
tests); the track's steps run in place by the window's own integrator, compared bit for bit.
"""
from __future__ import annotations

import threading

import numba
import numpy as np
import scipy.sparse as sp

from railexu.cosim.shared import SharedWheelContact, shared_worker_loop
from railexu.fem.background import compare_exchange, fetch_add, load_acquire
from railexu.fem.window import WindowedNewmark
from railexu.geometry import Alignment, RailLayout, TrackGeometry
from railexu.vehicle.contact_adapter import default_wheel_contact
from railexu.vehicle.parameters import VehicleParameters
from railexu.vehicle.rigid import RigidRails


@numba.njit(nogil=True)
def _claim_all(ctl, n, hits, mine):
    """Claim items 0 .. n-1 through the counter ctl[0]; count each claim in hits, the
    claims of this thread in mine."""
    c = 0
    while True:
        t = load_acquire(ctl, 0)
        if t >= n:
            return c
        if compare_exchange(ctl, 0, t, t + 1):
            hits[t] += 1
            mine[t] = 1
            fetch_add(ctl, 1, 1)
            c += 1


def test_two_threads_claim_every_item_exactly_once():
    n = 400_000
    ctl = np.zeros(4, np.int64)
    hits = np.zeros(n, np.int64)
    mine = [np.zeros(n, np.int64), np.zeros(n, np.int64)]
    counts = [0, 0]

    def run(k):
        counts[k] = _claim_all(ctl, n, hits, mine[k])
    threads = [threading.Thread(target=run, args=(k,)) for k in (0, 1)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    assert np.all(hits == 1)                      # none lost, none twice
    assert counts[0] + counts[1] == n == ctl[0] == ctl[1]
    assert np.all(mine[0] + mine[1] == 1)


def _inputs(rng, n_ws: int):
    """Kinematic inputs of the wheels of ``n_ws`` wheelsets on straight rigid rails: centred
    within +-3 mm, yawed within +-3 mrad, about 0.05 mm into the rails, rolling at 30 m/s."""
    geo = TrackGeometry(Alignment.straight(-30.0, 120.0), RailLayout.iberian())
    p = VehicleParameters.default()
    contact = default_wheel_contact(geo, p, n_wheelsets=n_ws)
    rails = RigidRails(geo)
    r0 = p.geometry.wheel_radius
    side = np.tile([0, 1], n_ws)
    x = np.repeat(10.0 + 2.5 * np.arange(n_ws), 2)
    rp, rf, rv, rw = rails.sections(side, x)
    crown = rp + geo.layout.crown_height * rf[:, :, 2]

    def draw():
        ws_pos = np.zeros((2 * n_ws, 3))
        ws_rot = np.zeros((2 * n_ws, 3, 3))
        for i in range(n_ws):
            yaw = rng.uniform(-3e-3, 3e-3)
            c, s = np.cos(yaw), np.sin(yaw)
            R = np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])
            z = 0.5 * (crown[2 * i, 2] + crown[2 * i + 1, 2]) + r0 - 5e-5
            pos = np.array([x[2 * i], rng.uniform(-3e-3, 3e-3), z])
            ws_pos[2 * i:2 * i + 2] = pos
            ws_rot[2 * i:2 * i + 2] = R
        ws_vel = np.tile([30.0, 0.0, 0.0], (2 * n_ws, 1))
        ws_omega = np.tile([0.0, 30.0 / r0, 0.0], (2 * n_ws, 1))
        return ws_pos, ws_rot, ws_vel, ws_omega, rp, rf, rv, rw
    return contact, draw


def test_shared_evaluations_equal_one_thread_and_the_track_steps_equal_steps_in_place():
    """Shared evaluations between background track steps: every output equals the
    evaluation in one thread bit for bit, and the track (the worker's other job) equals the
    same steps run in place; the background thread takes a part of the wheels."""
    rng = np.random.default_rng(5)
    serial, draw = _inputs(rng, 4)
    shared = SharedWheelContact(serial.c, serial.e0, serial.r0, serial.adaptive_scan)
    # the shared contact has its own state arrays: a second contact object for the reference
    ref, _ = _inputs(np.random.default_rng(5), 4)
    n = 600
    main_diag = 2e6 + 1e5 * np.sin(np.arange(n))
    K = sp.diags([main_diag, np.full(n - 1, -1e6), np.full(n - 1, -1e6)], [0, 1, -1],
                 format="csr")
    M = sp.diags(1.0 + 0.1 * np.cos(np.arange(n)), format="csr")
    C = 1e-3 * K + 2.0 * M
    bgw = WindowedNewmark(M, C, K, 2e-4, (0, n))
    inl = WindowedNewmark(M, C, K, 2e-4, (0, n))
    bgw.share_worker(shared_worker_loop, (shared.cctl, shared.job))
    n_eval = 0
    try:
        for step in range(400):
            idx = np.array([3 + step % 50, 300, 301])
            val = np.array([1e3 * np.sin(0.1 * step), -2e3, 5e2])
            bgw.step_sparse(idx, val, wait=False)
            inl.step_sparse(idx, val)
            for it in range(3):                      # Newton iterates of the vehicle's step
                full = it == 0
                args = draw()
                out_s, qyx_s, n_s = shared.evaluate(*args, full=full)
                out_r, qyx_r, n_r = ref.evaluate(*args, full=full)
                n_eval += 1
                assert out_s.tobytes() == out_r.tobytes(), (step, it)
                assert qyx_s.tobytes() == qyx_r.tobytes() and np.array_equal(n_s, n_r)
                assert shared.c.out_reg.tobytes() == ref.c.out_reg.tobytes()
            shared.commit()
            ref.commit()
            if step >= 100 and shared.n_wheels_here < shared.n_wheels_total:
                break
        for name in ("u", "v", "a"):
            assert getattr(bgw, name).tobytes() == getattr(inl, name).tobytes(), name
    finally:
        bgw.close()
    assert shared.n_wheels_total == 8 * n_eval
    assert shared.n_wheels_here < shared.n_wheels_total     # the worker took wheels
    assert np.count_nonzero(ref.c.out_wheel[:, 2]) >= 4     # loaded wheels were compared


def test_without_a_background_thread_the_vehicle_thread_evaluates_every_wheel():
    rng = np.random.default_rng(2)
    serial, draw = _inputs(rng, 2)
    shared = SharedWheelContact(serial.c, serial.e0, serial.r0, serial.adaptive_scan)
    ref, _ = _inputs(np.random.default_rng(2), 2)
    for _ in range(5):
        args = draw()
        a = shared.evaluate(*args)[0].copy()
        assert a.tobytes() == ref.evaluate(*args)[0].tobytes()
    assert shared.n_wheels_here == shared.n_wheels_total == 20
