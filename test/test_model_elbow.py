"""Elbow angle: the DESIGN definition, its gradient and the arm's symmetries."""

import numpy as np
import pytest

from dexter_model import RobotModel
from dexter_model.elbow import elbow_geometry


@pytest.fixture(scope="module")
def dexter():
    return RobotModel.from_yaml("dexter")


def design_elbow(S, E, W):
    """The definition exactly as DESIGN words it."""
    u = (W - S) / np.linalg.norm(W - S)
    v_e = (E - S) - u * (u @ (E - S))
    z = np.array([0.0, 0.0, 1.0])
    if np.hypot(u[0], u[1]) < 1e-6:
        z = np.array([1.0, 0.0, 0.0])
    v_ref = z - u * (u @ z)
    return np.arctan2(u @ np.cross(v_ref, v_e), v_ref @ v_e)


def configurations(model, count, seed):
    rng = np.random.default_rng(seed)
    qs = rng.uniform(model.limits.lower, model.limits.upper, size=(count, model.n))
    return [q for q in qs if model.elbow(q)[2] > 0.02]


def test_matches_design_definition(dexter):
    for q in configurations(dexter, 300, seed=5):
        F = dexter.frames(q)
        S, E, W = F[2, :3, 3], F[4, :3, 3], F[6, :3, 3]
        assert dexter.elbow_angle(q) == pytest.approx(design_elbow(S, E, W), abs=1e-12)


def test_vertical_shoulder_wrist_line_uses_base_x():
    S = np.zeros(3)
    W = np.array([0.0, 0.0, 0.6])
    E = np.array([0.0, 0.2, 0.3])
    assert elbow_geometry(S, E, W).angle == pytest.approx(design_elbow(S, E, W))
    assert elbow_geometry(S, E, W).angle == pytest.approx(np.pi / 2)


def test_gradient_matches_finite_differences(dexter):
    h = 1e-7
    for q in configurations(dexter, 100, seed=6):
        _, grad, _ = dexter.elbow(q)
        numeric = np.array(
            [(dexter.elbow_angle(q + h * e) - dexter.elbow_angle(q - h * e)) / (2 * h) for e in np.eye(8)]
        )
        np.testing.assert_allclose(grad, numeric, atol=1e-5)


def test_invariant_under_base_rotation_and_wrist_joints(dexter):
    """J0 turns the whole arm about the vertical; J6 and J7 move only the hand."""
    rng = np.random.default_rng(7)
    for q in configurations(dexter, 50, seed=8):
        moved = q.copy()
        moved[0] = rng.uniform(-np.pi, np.pi)
        moved[6:] = rng.uniform(-2.0, 2.0, size=2)
        assert dexter.elbow_angle(moved) == pytest.approx(dexter.elbow_angle(q), abs=1e-12)


def test_rotating_the_elbow_about_the_shoulder_wrist_line_adds_the_rotation():
    """The elbow angle is the swivel of E about the S-W line, right-handed about u."""
    from scipy.spatial.transform import Rotation

    rng = np.random.default_rng(9)
    for _ in range(100):
        S, E, W = rng.normal(size=(3, 3))
        base = elbow_geometry(S, E, W).angle
        delta = rng.uniform(-1.0, 1.0)
        u = (W - S) / np.linalg.norm(W - S)
        E_rot = S + Rotation.from_rotvec(delta * u).apply(E - S)
        swivel = elbow_geometry(S, E_rot, W).angle - base
        assert np.angle(np.exp(1j * (swivel - delta))) == pytest.approx(0.0, abs=1e-9)
