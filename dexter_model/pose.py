"""Conversions between homogeneous transforms and Dexter pose vectors.

A Dexter pose is ``p = [x, y, z, phi, theta, psi]``: position in mm and
orientation as Z-Y-Z Euler angles in degrees, ``R = Rz(phi) Ry(theta) Rz(psi)``.
Internally the model uses metres and rotation matrices.
"""

import math
import warnings

import numpy as np
from scipy.spatial.transform import Rotation

# Below this sin(theta) the Z-Y-Z decomposition is degenerate (theta = 0 or
# 180 deg): only phi + psi (or phi - psi) is defined, so psi is set to 0.
_GIMBAL_EPS = 1e-9


def zyz_to_matrix(phi, theta, psi):
    """Rotation matrix of Z-Y-Z Euler angles.

    Parameters
    ----------
    phi, theta, psi : float
        Euler angles, radians, ``R = Rz(phi) Ry(theta) Rz(psi)``.

    Returns
    -------
    numpy.ndarray
        3x3 rotation matrix.
    """
    return Rotation.from_euler("ZYZ", [phi, theta, psi]).as_matrix()


def matrix_to_zyz(R):
    """Z-Y-Z Euler angles of a rotation matrix, deterministic at gimbal lock.

    Parameters
    ----------
    R : array_like
        3x3 rotation matrix.

    Returns
    -------
    numpy.ndarray
        ``[phi, theta, psi]`` in radians, phi and psi in (-pi, pi], theta in
        [0, pi]. When theta is 0 or pi, psi is 0 and phi carries the whole
        rotation about z.
    """
    R = np.asarray(R, dtype=float)
    s_theta = np.hypot(R[0, 2], R[1, 2])
    theta = np.arctan2(s_theta, R[2, 2])
    if s_theta > _GIMBAL_EPS:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            phi, theta, psi = Rotation.from_matrix(R).as_euler("ZYZ")
    elif R[2, 2] > 0:
        # R = Rz(phi + psi): put it all in phi.
        phi, theta, psi = np.arctan2(R[1, 0], R[0, 0]), 0.0, 0.0
    else:
        # R = Rz(phi) Ry(pi) Rz(psi) = Rz(phi - psi) Ry(pi): psi = 0.
        phi, theta, psi = np.arctan2(-R[0, 1], R[1, 1]), np.pi, 0.0
    return np.array([wrap_angle(phi), theta, wrap_angle(psi)])


def wrap_angle(angle):
    """Wrap an angle (rad) to (-pi, pi]."""
    wrapped = math.fmod(angle + math.pi, 2.0 * math.pi)
    if wrapped <= 0.0:
        wrapped += 2.0 * math.pi
    return wrapped - math.pi


def transform_to_pose(T):
    """Dexter pose of a homogeneous transform.

    Parameters
    ----------
    T : array_like
        4x4 transform, translation in metres.

    Returns
    -------
    numpy.ndarray
        ``[x, y, z, phi, theta, psi]``: mm and degrees.
    """
    T = np.asarray(T, dtype=float)
    return np.concatenate([T[:3, 3] * 1000.0, np.degrees(matrix_to_zyz(T[:3, :3]))])


def pose_to_transform(p):
    """Homogeneous transform of a Dexter pose.

    Parameters
    ----------
    p : array_like
        ``[x, y, z, phi, theta, psi]``: mm and degrees.

    Returns
    -------
    numpy.ndarray
        4x4 transform, translation in metres.
    """
    p = np.asarray(p, dtype=float)
    if p.shape != (6,):
        raise ValueError(f"a pose has 6 values [x y z phi theta psi], got shape {p.shape}")
    T = np.eye(4)
    T[:3, :3] = zyz_to_matrix(*np.radians(p[3:]))
    T[:3, 3] = p[:3] / 1000.0
    return T


def rotation_error(R_goal, R):
    """Rotation vector taking ``R`` to ``R_goal``, in the base frame.

    Parameters
    ----------
    R_goal, R : array_like
        3x3 rotation matrices.

    Returns
    -------
    numpy.ndarray
        Axis times angle (rad) of ``R_goal R^T``.
    """
    return Rotation.from_matrix(np.asarray(R_goal) @ np.asarray(R).T).as_rotvec()


def matrix_to_quaternion(R):
    """Unit quaternion ``(x, y, z, w)`` of a rotation matrix, with ``w >= 0``.

    Shepperd's method on plain floats: the state publisher calls this at the
    state rate, where scipy's ``Rotation`` costs some 50 us per call for one
    matrix against about 1 us here. Tested against scipy.
    """
    (r00, r01, r02), (r10, r11, r12), (r20, r21, r22) = R[0][:3], R[1][:3], R[2][:3]
    trace = r00 + r11 + r22
    if trace > 0.0:
        s = 2.0 * math.sqrt(1.0 + trace)
        q = ((r21 - r12) / s, (r02 - r20) / s, (r10 - r01) / s, 0.25 * s)
    elif r00 > r11 and r00 > r22:
        s = 2.0 * math.sqrt(1.0 + r00 - r11 - r22)
        q = (0.25 * s, (r01 + r10) / s, (r02 + r20) / s, (r21 - r12) / s)
    elif r11 > r22:
        s = 2.0 * math.sqrt(1.0 + r11 - r00 - r22)
        q = ((r01 + r10) / s, 0.25 * s, (r12 + r21) / s, (r02 - r20) / s)
    else:
        s = 2.0 * math.sqrt(1.0 + r22 - r00 - r11)
        q = ((r02 + r20) / s, (r12 + r21) / s, 0.25 * s, (r10 - r01) / s)
    norm = math.sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3])
    sign = 1.0 if q[3] >= 0.0 else -1.0
    return tuple(sign * v / norm for v in q)
