"""The damped least-squares step of the IK (dexter_planner.ik.step): singularity test and damping."""

import numpy as np
import pytest

from dexter_model import RobotModel
from dexter_planner.ik import IKSolver

EPSILON = 0.02  # singular_epsilon = singular_damping (the solver's defaults)
SIGMA_WEAK = 0.005  # below EPSILON: the Jacobian is near-singular


@pytest.fixture(scope="module")
def newton():
    solver = IKSolver(RobotModel.from_yaml("dexter"), library_size=0)
    assert solver.newton.singular_epsilon == EPSILON and solver.newton.singular_step == 0.1
    return solver.newton


def jacobian(sigmas, k=8, seed=4):
    """Task Jacobian J = U diag(sigmas) V^T (m x k, m = len(sigmas)) with random orthonormal U, V."""
    rng = np.random.default_rng(seed)
    m = len(sigmas)
    U = np.linalg.qr(rng.normal(size=(m, m)))[0]
    V = np.linalg.qr(rng.normal(size=(k, m)))[0]
    return U @ np.diag(sigmas) @ V.T, U, V


def lm_step(J, rhs, lam2):
    """Plain damped step J^T (J J^T + lam2 I)^-1 rhs."""
    return J.T @ np.linalg.solve(J @ J.T + lam2 * np.eye(J.shape[0]), rhs)


def lam2_of(newton, e):
    merit = float(e @ e)
    return newton.damping2 + newton.damping_gain * merit, merit


def test_large_step_in_proportion_to_the_error_is_not_damped_for_singularity(newton):
    # J is near-singular (sigma_min = 0.005 < epsilon) but the error lies along a strong direction:
    # |dq| = 0.5 rad is large (above singular_step) yet |dq| <= |e| / epsilon, so sigma_min < epsilon
    # is not what makes it large and the step stays the plain Levenberg-Marquardt step.
    J, U, _ = jacobian([1.0] * 6 + [SIGMA_WEAK])
    e = 0.5 * U[:, 0]
    lam2, merit = lam2_of(newton, e)
    dq = np.array(newton.step(J.T.copy(), e, None, lam2, merit))
    assert np.abs(dq).max() > newton.singular_step
    assert np.linalg.norm(dq) * EPSILON <= np.linalg.norm(e)
    np.testing.assert_allclose(dq, lm_step(J, e, lam2), rtol=1e-12, atol=1e-15)


def test_step_out_of_proportion_is_damped(newton):
    # the error along the weak direction: |dq| would be 1.7 rad > |e| / epsilon = 0.5 rad
    J, U, V = jacobian([1.0] * 6 + [SIGMA_WEAK])
    e = 0.01 * U[:, 6]
    lam2, merit = lam2_of(newton, e)
    assert np.linalg.norm(lm_step(J, e, lam2)) > np.linalg.norm(e) / EPSILON
    dq = np.array(newton.step(J.T.copy(), e, None, lam2, merit))
    extra = EPSILON ** 2 * (1.0 - (SIGMA_WEAK / EPSILON) ** 2)
    expected = SIGMA_WEAK / (SIGMA_WEAK ** 2 + lam2 + extra + 1e-12) * 0.01 * V[:, 6]
    np.testing.assert_allclose(dq, expected, rtol=1e-9, atol=1e-15)
    assert np.linalg.norm(dq) < 0.13


def test_small_step_near_a_singular_solution_is_not_damped(newton):
    # near a solution at a singularity: |dq| > |e| / epsilon, but the step is small (2 mrad)
    J, U, _ = jacobian([1.0] * 6 + [SIGMA_WEAK])
    e = 1e-5 * U[:, 6]
    lam2, merit = lam2_of(newton, e)
    dq = np.array(newton.step(J.T.copy(), e, None, lam2, merit))
    assert np.linalg.norm(dq) > np.linalg.norm(e) / EPSILON and np.abs(dq).max() < newton.singular_step
    np.testing.assert_allclose(dq, lm_step(J, e, lam2), rtol=1e-9, atol=1e-15)


def test_singularity_test_uses_the_right_hand_side_with_null_space_motion(newton):
    # a tiny task error but a large null-space proposal z: the step solves J dq = e - J z, whose
    # size (not that of e) bounds |dq| * sigma_min; no singular damping here
    J, U, V = jacobian([1.0] * 6 + [SIGMA_WEAK])
    e = 1e-4 * U[:, 0]
    z = 0.4 * V[:, 0]
    lam2, merit = lam2_of(newton, e)
    dq = np.array(newton.step(J.T.copy(), e, z.tolist(), lam2, merit))
    # without singular damping: equal to the LM step to rounding (|z| = 0.4 rad cancels out)
    np.testing.assert_allclose(dq, z + lm_step(J, e - J @ z, lam2), rtol=1e-9, atol=1e-12)


def test_failed_factorisation_is_a_singular_step():
    # no damping at all and an elbow row of zeros (|v_e| = 0): J J^T is singular, the Cholesky
    # factorisation fails, and the step is the damped least-squares one with the full lambda_max^2
    solver = IKSolver(RobotModel.from_yaml("dexter"), library_size=0, damping=0.0, damping_gain=0.0)
    J, _, _ = jacobian([1.0, 0.9, 0.8, 0.7, 0.6, 0.5, 0.3])
    J[6] = 0.0
    e = np.array([0.3, -0.2, 0.1, 0.2, 0.1, -0.3, 0.01])
    dq = np.array(solver.newton.step(J.T.copy(), e, None, 0.0, float(e @ e)))
    assert np.all(np.isfinite(dq))
    np.testing.assert_allclose(dq, lm_step(J, e, EPSILON ** 2 + 1e-12), rtol=1e-9, atol=1e-15)


def test_step_without_singularity_is_the_levenberg_marquardt_step(newton):
    J, U, _ = jacobian([1.0, 0.9, 0.8, 0.7, 0.6, 0.5, 0.3])
    e = 0.05 * U[:, 6] + 0.02 * U[:, 1]
    lam2, merit = lam2_of(newton, e)
    dq = np.array(newton.step(J.T.copy(), e, None, lam2, merit))
    np.testing.assert_allclose(dq, lm_step(J, e, lam2), rtol=1e-9, atol=1e-15)


def test_sigma_min_of_an_overdetermined_task(newton):
    # 3 free joints for 7 task rows (joints fixed): J J^T has four zero eigenvalues, the smallest
    # singular value of J is the third one (0.01), and the damping follows it
    J, U, V = jacobian([1.0, 0.9, 0.01], k=3)
    J = np.vstack([J, np.zeros((4, 3))])
    U = np.vstack([U, np.zeros((4, 3))])
    e = 0.01 * U[:, 2]
    lam2, merit = lam2_of(newton, e)
    dq = np.array(newton.step(J.T.copy(), e, None, lam2, merit))
    extra = EPSILON ** 2 * (1.0 - (0.01 / EPSILON) ** 2)
    expected = 0.01 / (0.01 ** 2 + lam2 + extra + 1e-12) * 0.01 * V[:, 2]
    np.testing.assert_allclose(dq, expected, rtol=1e-9, atol=1e-15)
