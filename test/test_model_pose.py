"""Dexter pose vectors: Z-Y-Z Euler angles in degrees, positions in mm."""

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from dexter_model.pose import matrix_to_quaternion, matrix_to_zyz, pose_to_transform, transform_to_pose, zyz_to_matrix


def rz(t):
    c, s = np.cos(t), np.sin(t)
    return np.array([[c, -s, 0], [s, c, 0], [0, 0, 1]])


def ry(t):
    c, s = np.cos(t), np.sin(t)
    return np.array([[c, 0, s], [0, 1, 0], [-s, 0, c]])


def test_convention_is_rz_ry_rz():
    phi, theta, psi = 0.3, 1.1, -2.0
    np.testing.assert_allclose(zyz_to_matrix(phi, theta, psi), rz(phi) @ ry(theta) @ rz(psi), atol=1e-15)


def test_round_trip_on_random_rotations():
    for R in Rotation.random(500, random_state=4).as_matrix():
        angles = matrix_to_zyz(R)
        assert 0.0 <= angles[1] <= np.pi
        assert -np.pi < angles[0] <= np.pi and -np.pi < angles[2] <= np.pi
        np.testing.assert_allclose(zyz_to_matrix(*angles), R, atol=1e-12)


@pytest.mark.parametrize("theta", [0.0, np.pi])
@pytest.mark.parametrize("phi, psi", [(0.4, 0.0), (0.4, 0.7), (-2.5, 1.0), (3.0, 3.0)])
def test_degenerate_theta_is_deterministic(theta, phi, psi):
    R = zyz_to_matrix(phi, theta, psi)
    angles = matrix_to_zyz(R)
    assert angles[1] == theta
    assert angles[2] == 0.0
    np.testing.assert_allclose(zyz_to_matrix(*angles), R, atol=1e-12)
    # The same rotation always gives the same angles.
    np.testing.assert_array_equal(angles, matrix_to_zyz(R.copy()))


def test_pose_round_trip_in_dexter_units():
    p = np.array([529.0, -581.5, 12.0, 75.0, 90.0, 90.0])
    T = pose_to_transform(p)
    np.testing.assert_allclose(T[:3, 3], [0.529, -0.5815, 0.012])
    np.testing.assert_allclose(transform_to_pose(T), p, atol=1e-10)


def test_pose_needs_six_values():
    with pytest.raises(ValueError, match="6 values"):
        pose_to_transform([1.0, 2.0, 3.0])


def test_fast_quaternion_matches_scipy():
    rotations = Rotation.random(500, random_state=5)
    special = Rotation.from_rotvec([[np.pi, 0, 0], [0, np.pi, 0], [0, 0, np.pi], [0, 0, 0]])
    for R in np.concatenate([rotations.as_matrix(), special.as_matrix()]):
        expected = Rotation.from_matrix(R).as_quat()
        expected = expected if expected[3] >= 0 else -expected
        got = np.array(matrix_to_quaternion(R))
        assert np.allclose(got, expected, atol=1e-12) or np.allclose(got, -expected, atol=1e-12)
        assert got[3] >= 0.0
