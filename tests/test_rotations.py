"""Rotation vector <-> matrix (railexu.geometry.rotations, the one definition) and the numba
kernel of the co-simulation's hot loop (railexu.vehicle.adapter.rotvec_matrix_core).

References: closed forms — a rotation about z by a turns e_x into (cos a, sin a, 0); the axis is
fixed by its rotation; R is orthonormal with det 1; a rotation by pi/2 about x maps e_y to e_z;
and Rodrigues' formula written out in the test.
"""
from __future__ import annotations

import numpy as np
import pytest

from railexu.geometry.rotations import matrix_to_rotvec, rotvec_to_matrix


def _rodrigues(th):
    a = np.linalg.norm(th)
    K = np.array([[0, -th[2], th[1]], [th[2], 0, -th[0]], [-th[1], th[0], 0]])
    if a == 0:
        return np.eye(3)
    return np.eye(3) + np.sin(a) / a * K + (1 - np.cos(a)) / a ** 2 * K @ K


def test_closed_forms_and_round_trip():
    th = np.array([[0, 0, 0.3], [0.1, -0.2, 0.05], [np.pi / 2, 0, 0], [0, 0, 0], [1e-9, 2e-9, 0]])
    R = rotvec_to_matrix(th)
    assert R.shape == (5, 3, 3) and rotvec_to_matrix(th[1]).shape == (3, 3)
    assert R[0] @ [1, 0, 0] == pytest.approx([np.cos(0.3), np.sin(0.3), 0], abs=1e-15)
    np.testing.assert_allclose(R[1] @ th[1], th[1], atol=1e-15)
    np.testing.assert_allclose(R[2] @ [0, 1, 0], [0, 0, 1], atol=1e-15)
    for k in range(5):
        np.testing.assert_allclose(R[k], _rodrigues(th[k]), atol=1e-15)
        np.testing.assert_allclose(R[k].T @ R[k], np.eye(3), atol=1e-15)
        assert np.linalg.det(R[k]) == pytest.approx(1.0)
    np.testing.assert_allclose(matrix_to_rotvec(R), th, atol=1e-14)


def test_numba_kernel_matches():
    from railexu.vehicle.adapter import rotvec_matrix_core
    rng = np.random.default_rng(3)
    for th in [*rng.normal(size=(20, 3)), np.zeros(3), np.array([1e-13, 0, 0])]:
        out = np.empty((3, 3))
        rotvec_matrix_core(np.ascontiguousarray(th), out)
        np.testing.assert_allclose(out, _rodrigues(th), atol=1e-14)


def test_rotation_vector_wrap_keeps_the_rotation():
    """Reference: Rodrigues' formula written out in the test. ``rotvec_wrap_core`` must leave
    every wheelset's rotation unchanged, bring ``|theta|`` into ``[0, pi]`` (for
    ``pi < |theta| < 3 pi``, the range a reset keeps it in) and touch only the nodes with
    ``|theta| > pi``."""
    from railexu.vehicle.adapter import rotvec_wrap_core

    rng = np.random.default_rng(3)
    idx = np.array([0, 9, 21], np.int64)
    ref = rng.standard_normal((3, 6)) * 0.1
    q = rng.standard_normal(30) * 0.01
    axes = rng.standard_normal((3, 3))
    axes /= np.linalg.norm(axes, axis=1)[:, None]
    for i, ang in enumerate([2.0, 3.5, 9.0]):   # below pi, above pi, near 3 pi
        q[idx[i] + 3:idx[i] + 6] = ang * axes[i] - ref[i, 3:6]
    th0 = ref[:, 3:6] + q[idx[:, None] + np.arange(3, 6)]
    q1 = q.copy()
    assert rotvec_wrap_core(q1, idx, ref) == 2
    th1 = ref[:, 3:6] + q1[idx[:, None] + np.arange(3, 6)]
    np.testing.assert_array_equal(th1[0], th0[0])
    for i in range(3):
        np.testing.assert_allclose(_rodrigues(th1[i]), _rodrigues(th0[i]), atol=1e-13)
        assert np.linalg.norm(th1[i]) <= np.pi + 1e-12
    mask = np.ones(30, bool)
    mask[(idx[1:, None] + np.arange(3, 6)).ravel()] = False
    np.testing.assert_array_equal(q1[mask], q[mask])


def test_joint_error_is_the_largest_offset():
    """Reference: an axlebox placed in the test exactly at ``x_ws + arm e_y`` (the axle of a
    wheelset turned by Rodrigues' formula) has no error; moved by a known vector its error is
    that vector's largest component."""
    from railexu.vehicle.adapter import joint_error_core

    R = _rodrigues(np.array([0.1, 1.3, -0.2]))[None]
    ws_pos = np.array([[10.0, 0.2, 0.5]])
    arm = np.array([1.0, -1.0])
    ab_ws = np.array([0, 0], np.int64)
    ab_idx = np.array([0, 3], np.int64)
    ab_ref = ws_pos[[0, 0]] + arm[:, None] * R[0][:, 1][None, :] - 0.25
    q = np.full(6, 0.25)
    assert joint_error_core(q, ab_idx, ab_ref, ab_ws, arm, ws_pos, R) == pytest.approx(0.0, abs=1e-15)
    q[4] += 3e-6
    q[2] -= 5e-6
    assert joint_error_core(q, ab_idx, ab_ref, ab_ws, arm, ws_pos, R) == pytest.approx(5e-6, rel=1e-9)
    assert joint_error_core(q, ab_idx[:0], ab_ref[:0], ab_ws[:0], arm[:0], ws_pos, R) == 0.0
