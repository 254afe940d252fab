"""Notation section and Eq. (7), checked against SciPy's Rotation (an independent implementation)."""

import numpy as np
import pytest
from conftest import random_rotation, rel_err
from scipy.spatial.transform import Rotation

import vcpflight as vf


def test_exp_log_match_scipy_rotvec(rng):
    for _ in range(200):
        phi = rng.normal(size=3)
        phi *= rng.uniform(0, np.pi - 1e-6) / np.linalg.norm(phi)
        R = vf.exp_so3(phi)
        np.testing.assert_allclose(R, Rotation.from_rotvec(phi).as_matrix(), atol=1e-14)
        np.testing.assert_allclose(vf.log_so3(R), phi, atol=1e-12)


def test_quaternions_match_scipy_scalar_last(rng):
    for _ in range(200):
        R = random_rotation(rng)
        q = vf.rot_to_quat(R)  # (w, x, y, z), w >= 0
        qs = Rotation.from_matrix(R).as_quat()  # (x, y, z, w)
        qs = qs * np.sign(qs[3])
        np.testing.assert_allclose(q, [qs[3], *qs[:3]], atol=1e-14)
        np.testing.assert_allclose(vf.quat_to_rot(q), R, atol=1e-14)


def test_hat_vee_axis_angle(rng):
    w, y = rng.normal(size=3), rng.normal(size=3)
    np.testing.assert_allclose(vf.hat(w) @ y, np.cross(w, y), rtol=1e-15, atol=1e-15)
    np.testing.assert_allclose(vf.vee(vf.hat(w)), w)
    np.testing.assert_allclose(
        vf.axis_angle([0, 0, 2.0], 0.3), Rotation.from_rotvec([0, 0, 0.3]).as_matrix(), atol=1e-15
    )


def test_rotation_distance_eq7(rng):
    for _ in range(50):
        R1, R2 = random_rotation(rng), random_rotation(rng)
        d = vf.rotation_distance(R1, R2)
        assert d == pytest.approx(np.linalg.norm(np.eye(3) - R1.T @ R2, "fro"), rel=1e-13)
        theta = Rotation.from_matrix(R1.T @ R2).magnitude()
        assert d == pytest.approx(2 * np.sqrt(1 - np.cos(theta)), rel=1e-10)


def test_tilt_projection_quat_derivative(rng):
    assert vf.tilt_angle(vf.axis_angle([1, 0, 0], np.pi / 4)) == pytest.approx(np.pi / 4, rel=1e-15)
    R = random_rotation(rng)
    noisy = R + 1e-4 * rng.normal(size=(3, 3))
    P = vf.project_to_so3(noisy)
    assert vf.orthonormality_error(P) < 1e-14
    assert rel_err(P, R) < 1e-3
    q = vf.rot_to_quat(R)
    w = rng.normal(size=3)
    dq = vf.quat_derivative(q, w)
    np.testing.assert_allclose(dq, 0.5 * vf.quat_multiply(q, [0, *w]), atol=1e-15)
