"""Forward kinematics, Jacobian and manipulability of the DH model."""

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from dexter_model import RobotModel

DH_TABLE = [  # a mm, d mm, alpha rad (seed 001)
    (0, 0, np.pi / 2),
    (144, 450, -np.pi / 2),
    (0, 0, np.pi / 2),
    (-100, 350, -np.pi / 2),
    (0, 0, np.pi / 2),
    (-24, 250, -np.pi / 2),
    (0, 0, np.pi / 2),
    (100, 0, 0),
]


@pytest.fixture(scope="module")
def dexter():
    return RobotModel.from_yaml("dexter")


def independent_fk(q):
    """The DH chain written out with elementary transforms (mm)."""

    def rz(t):
        c, s = np.cos(t), np.sin(t)
        return np.array([[c, -s, 0, 0], [s, c, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1]])

    def rx(t):
        c, s = np.cos(t), np.sin(t)
        return np.array([[1, 0, 0, 0], [0, c, -s, 0], [0, s, c, 0], [0, 0, 0, 1]])

    def trans(x, y, z):
        T = np.eye(4)
        T[:3, 3] = [x, y, z]
        return T

    T = np.eye(4)
    for (a, d, alpha), theta in zip(DH_TABLE, q):
        T = T @ rz(theta) @ trans(0, 0, d) @ trans(a, 0, 0) @ rx(alpha)
    return T


def random_configurations(model, count, seed):
    rng = np.random.default_rng(seed)
    return rng.uniform(model.limits.lower, model.limits.upper, size=(count, model.n))


def test_stretched_arm_matches_design(dexter):
    np.testing.assert_allclose(dexter.pose(np.zeros(8))[:3], [120.0, -1050.0, 0.0], atol=1e-9)


def test_home_pose_is_documented_and_not_singular(dexter):
    np.testing.assert_allclose(dexter.to_user(dexter.home), [0, 0, 60, 0, 60, 0, 45, 0])
    np.testing.assert_allclose(dexter.pose(dexter.home), [529.02266, -581.50525, 0.0, 75.0, 90.0, 90.0], atol=1e-4)
    assert dexter.manipulability(dexter.home) > 0.2
    assert dexter.within_limits(dexter.home)


def test_fk_matches_independent_chain(dexter):
    for q in random_configurations(dexter, 200, seed=1):
        T = dexter.fk(q)
        T_ref = independent_fk(q)
        np.testing.assert_allclose(T[:3, 3] * 1000.0, T_ref[:3, 3], atol=1e-9)
        np.testing.assert_allclose(T[:3, :3], T_ref[:3, :3], atol=1e-12)


def test_every_frame_is_the_partial_product(dexter):
    q = random_configurations(dexter, 1, seed=2)[0]
    frames = dexter.frames(q)
    A = dexter.link_transforms(q)
    np.testing.assert_allclose(frames[0], np.eye(4))
    for i in range(8):
        np.testing.assert_allclose(frames[i + 1], frames[i] @ A[i], atol=1e-12)


def numeric_jacobian(model, q, h=1e-6):
    J = np.zeros((6, model.n))
    T0 = model.fk(q)
    for i in range(model.n):
        dq = np.zeros(model.n)
        dq[i] = h
        Tp, Tm = model.fk(q + dq), model.fk(q - dq)
        J[:3, i] = (Tp[:3, 3] - Tm[:3, 3]) / (2 * h)
        J[3:, i] = (
            Rotation.from_matrix(Tp[:3, :3] @ T0[:3, :3].T).as_rotvec()
            - Rotation.from_matrix(Tm[:3, :3] @ T0[:3, :3].T).as_rotvec()
        ) / (2 * h)
    return J


@pytest.mark.parametrize("name", ["dexter", "scara"])
def test_jacobian_matches_finite_differences(name):
    model = RobotModel.from_yaml(name)
    for q in random_configurations(model, 50, seed=3):
        np.testing.assert_allclose(model.jacobian(q), numeric_jacobian(model, q), atol=1e-7)


def test_scara_reproduces_seed_manipulability_table():
    scara = RobotModel.from_yaml("scara")
    configurations = [
        (np.pi / 4, -np.pi / 2),
        (np.pi / 6, -np.pi / 3),
        (np.pi / 12, -np.pi / 6),
        (np.pi / 3, -2 * np.pi / 3),
        (2 * np.pi / 5, -4 * np.pi / 5),
        (0.0, 0.0),
    ]
    seed_table = [0.2500, 0.2165, 0.1250, 0.2165, 0.1469, 0.0]
    for (t1, t2), w_seed in zip(configurations, seed_table):
        q = np.array([t1, t2, 0.1, 0.0])
        w = scara.manipulability(q, rows=[0, 1], joints=[0, 1])
        assert w == pytest.approx(w_seed, abs=5e-5)


def test_scara_prismatic_joint_moves_along_z():
    scara = RobotModel.from_yaml("scara")
    q = np.array([0.3, -0.2, 0.0, 0.1])
    dz = scara.fk(q + [0, 0, 0.05, 0])[:3, 3] - scara.fk(q)[:3, 3]
    np.testing.assert_allclose(dz, [0, 0, 0.05], atol=1e-12)
    np.testing.assert_allclose(scara.to_user([0, 0, 0.05, 0])[2], 50.0)


def test_limit_violations_name_the_joint_and_the_limit(dexter):
    q = dexter.home.copy()
    q[3] = np.radians(130.0)
    (message,) = dexter.limit_violations(q)
    assert "J3" in message and "130.000 deg" in message and "[-120.0, 120.0]" in message
    assert not dexter.within_limits(q)
