"""Inverse kinematics (dexter_planner.ik): fused kernel against the model, round trips, failures."""

import copy
import math

import numpy as np
import pytest

from dexter_model import RobotModel, load_config
from dexter_model.kernel import FusedKernel
from dexter_model.pose import pose_to_transform, rotation_error, wrap_angle
from dexter_planner.ik import IKFailure, IKSolution, IKSolver

TOL_MM = 1e-3
TOL_DEG = 1e-3


@pytest.fixture(scope="module")
def model():
    return RobotModel.from_yaml("dexter")


@pytest.fixture(scope="module")
def solver(model):
    return IKSolver(model)


def random_q(model, count, seed):
    rng = np.random.default_rng(seed)
    return rng.uniform(model.limits.lower, model.limits.upper, size=(count, model.n))


def elbow_samples(model, count, seed):
    """Random joint vectors whose elbow offset |v_e| is at least 20 mm (well-conditioned elbow)."""
    return [q for q in random_q(model, 2 * count, seed) if model.elbow(q)[2] >= 0.02][:count]


def check_solution(model, sol, T, elbow=None, j0=None):
    """The solution reaches the goal (checked with the numpy model) inside the limits."""
    assert sol.success, sol.reason
    assert sol.reason == "" and sol.failure is None
    assert model.within_limits(sol.q)
    F = model.fk(sol.q)
    assert np.linalg.norm(F[:3, 3] - T[:3, 3]) * 1000.0 <= TOL_MM * (1 + 1e-6)
    assert math.degrees(np.linalg.norm(rotation_error(T[:3, :3], F[:3, :3]))) <= TOL_DEG * (1 + 1e-6)
    assert sol.position_residual_mm <= TOL_MM and sol.orientation_residual_deg <= TOL_DEG
    if elbow is None:
        assert math.isnan(sol.elbow_residual_deg)
    else:
        error = wrap_angle(elbow - model.elbow_angle(sol.q))
        assert abs(math.degrees(error)) < 0.01
        assert sol.elbow_residual_deg <= TOL_DEG
    if j0 is not None:
        assert sol.q[0] == j0  # bit for bit


# --- fused kernel ------------------------------------------------------------


def modified_dexter():
    """Dexter with a tilted, shifted base, a tool offset and theta offsets: exercises every kernel path."""
    config = copy.deepcopy(load_config("dexter"))
    c, s = math.cos(0.3), math.sin(0.3)
    config["base"] = {"translation_mm": [10.0, -20.0, 30.0], "rotation_matrix": [[c, -s, 0], [s, c, 0], [0, 0, 1]]}
    config["tool"] = {"translation_mm": [5.0, 0.0, 40.0], "rotation_matrix": [[1, 0, 0], [0, 0, -1], [0, 1, 0]]}
    for i, joint in enumerate(config["joints"]):
        joint["theta_offset_deg"] = 7.0 * (i - 3)
    return RobotModel(config)


@pytest.mark.parametrize("name", ["dexter", "modified", "scara"])
def test_kernel_equals_model(name):
    model = modified_dexter() if name == "modified" else RobotModel.from_yaml(name)
    kernel = FusedKernel(model)
    for q in random_q(model, 25, 3):
        np.testing.assert_allclose(kernel.fk(q), model.fk(q), rtol=0, atol=1e-14)
        np.testing.assert_allclose(kernel.jacobian(q), model.jacobian(q), rtol=0, atol=1e-14)
        generated = kernel.frames(q.tolist())
        generic = kernel.frames_generic(q.tolist())
        for a, b in zip(generated, generic):
            np.testing.assert_allclose(np.array(a, dtype=float), np.array(b, dtype=float), rtol=0, atol=1e-14)
        if model.elbow_frames:
            angle, grad, offset = kernel.elbow(q)
            angle_m, grad_m, offset_m = model.elbow(q)
            assert angle == pytest.approx(angle_m, abs=1e-12)
            assert offset == pytest.approx(offset_m, abs=1e-14)
            np.testing.assert_allclose(grad, grad_m, rtol=1e-9, atol=1e-10)
            # the generated Jacobian with the elbow row (scaled by the offset)
            O, Z, _, p = kernel.frames(q.tolist())
            _, off, gS, gE, gW = kernel.elbow_terms(O)
            J7 = np.array(kernel.jacobian_elbow(O, Z, p, gS, gE, gW, off)).T
            np.testing.assert_allclose(J7[:6], model.jacobian(q), rtol=0, atol=1e-14)
            np.testing.assert_allclose(J7[6], off * grad_m, rtol=1e-9, atol=1e-10)


def test_modified_model_round_trip():
    model = modified_dexter()
    solver = IKSolver(model, library_size=1000)
    for q in elbow_samples(model, 5, 8):
        T = model.fk(q)
        elbow = model.elbow_angle(q)
        check_solution(model, solver.solve(T, elbow=elbow), T, elbow)


# --- round trips ----------------------------------------------------------------


def test_round_trip_pose_and_elbow(model, solver):
    for q in elbow_samples(model, 30, 11):
        T = model.fk(q)
        elbow = model.elbow_angle(q)
        check_solution(model, solver.solve(T, elbow=elbow), T, elbow)


def test_round_trip_pose_only(model, solver):
    for q in random_q(model, 30, 12):
        T = model.fk(q)
        check_solution(model, solver.solve(T), T)


def test_round_trip_j0_fixed(model, solver):
    for q in elbow_samples(model, 30, 13):
        T = model.fk(q)
        elbow = model.elbow_angle(q)
        j0 = float(q[0])
        sol = solver.solve(T, elbow=elbow, j0=j0)
        check_solution(model, sol, T, elbow, j0)
        sol = solver.solve(T, elbow=elbow, fixed={0: j0})
        check_solution(model, sol, T, elbow, j0)


def test_solve_pose_in_dexter_units(model, solver):
    q = np.radians([20.0, -30.0, 40.0, 10.0, 50.0, -20.0, 30.0, 15.0])
    p = model.pose(q)
    elbow_deg = math.degrees(model.elbow_angle(q))
    sol = solver.solve_pose(p, elbow_deg=elbow_deg, j0_deg=20.0)
    check_solution(model, sol, pose_to_transform(p), math.radians(elbow_deg), math.radians(20.0))
    np.testing.assert_allclose(sol.q_deg, np.degrees(sol.q))


def test_elbow_angle_wraps(model, solver):
    q = elbow_samples(model, 1, 14)[0]
    T = model.fk(q)
    elbow = model.elbow_angle(q)
    for target in (elbow + 2 * math.pi, elbow - 4 * math.pi):
        check_solution(model, solver.solve(T, elbow=target), T, elbow)
    assert wrap_angle(math.pi) == math.pi
    assert wrap_angle(-math.pi) == math.pi
    assert wrap_angle(3 * math.pi / 2) == pytest.approx(-math.pi / 2)


def test_elbow_near_180_deg(model, solver):
    # turn the elbow of a sample to about 180 deg with the 8-joint solve, then ask across the cut
    q = elbow_samples(model, 1, 15)[0]
    T = model.fk(q)
    first = solver.solve(T, elbow=math.radians(179.9995), q0=q)
    assert first.success, first.reason
    across = solver.solve(T, elbow=math.radians(-179.9995), q0=first.q)
    check_solution(model, across, T, math.radians(-179.9995))


def test_warm_start_converges_in_few_iterations(model, solver):
    rng = np.random.default_rng(16)
    for q in elbow_samples(model, 20, 16):
        T = model.fk(q)
        elbow = model.elbow_angle(q)
        # one path step: ~2 mm / 1 deg
        angle, grad, offset = model.elbow(q)
        J = np.vstack([model.jacobian(q), offset * grad])
        dx = np.concatenate([rng.normal(size=3), rng.normal(size=3), [0.0]])
        dx[:3] *= 0.002 / np.linalg.norm(dx[:3])
        dx[3:6] *= math.radians(1.0) / np.linalg.norm(dx[3:6])
        dx[6] = offset * math.radians(1.0)
        q0 = np.clip(q + np.linalg.pinv(J) @ dx, model.limits.lower, model.limits.upper)
        sol = solver.solve(T, elbow=elbow, q0=q0)
        check_solution(model, sol, T, elbow)
        assert sol.iterations <= 4
        assert sol.restarts == 0
        assert np.max(np.abs(sol.q - q0)) < 0.2  # stays on the branch of the start


def test_exact_start_needs_no_iteration(model, solver):
    q = elbow_samples(model, 1, 17)[0]
    T = model.fk(q)
    sol = solver.solve(T, elbow=model.elbow_angle(q), q0=q)
    assert sol.success and sol.iterations == 0
    np.testing.assert_array_equal(sol.q, q)


def test_deterministic(model, solver):
    q = elbow_samples(model, 1, 18)[0]
    T = model.fk(q)
    a = solver.solve(T, elbow=model.elbow_angle(q), j0=float(q[0]))
    b = solver.solve(T, elbow=model.elbow_angle(q), j0=float(q[0]))
    np.testing.assert_array_equal(a.q, b.q)
    assert a.iterations == b.iterations


def test_singular_stretched_arm(model, solver):
    # q = 0 is the stretched arm (singular, at the boundary of the workspace)
    T = model.fk(np.zeros(model.n))
    sol = solver.solve(T)
    assert model.within_limits(sol.q)
    if sol.success:
        check_solution(model, sol, T)
    else:
        assert isinstance(sol.failure, IKFailure)
        assert sol.reason.startswith(sol.failure.value + ": ")


def test_null_space_keeps_joints_off_limits(model):
    # a pose-only solve started near a limit: the null-space motion moves J7 inward
    solver = IKSolver(model, null_gain=1.0, library_size=0)
    q = np.radians([10.0, 20.0, 30.0, 20.0, 40.0, 10.0, 30.0, 0.0])
    T = model.fk(q)
    q0 = q.copy()
    q0[4] = model.limits.upper[4] - 1e-3
    sol = solver.solve(T, q0=q0)
    check_solution(model, sol, T)
    assert sol.q[4] < q0[4]


# --- failures ----------------------------------------------------------------------


def test_unreachable_fails_fast(model, solver):
    T = pose_to_transform([2000.0, 0.0, 0.0, 0.0, 0.0, 0.0])
    for kwargs in ({}, {"elbow": 0.5}, {"elbow": 0.5, "j0": 0.1}):
        sol = solver.solve(T, **kwargs)
        assert isinstance(sol, IKSolution)
        assert not sol.success
        assert sol.failure is IKFailure.UNREACHABLE
        assert sol.reason.startswith("unreachable: ")
        assert "1087.6 mm" in sol.reason  # the maximum reach
        assert sol.iterations == 0  # refused before any iteration: fast by construction, not by the clock
        assert model.within_limits(sol.q)


def test_j0_outside_its_limits(model, solver):
    T = model.fk(model.home)
    sol = solver.solve(T, elbow=model.elbow_angle(model.home), j0=math.radians(180.0))
    assert not sol.success
    assert sol.failure is IKFailure.JOINT_LIMITS
    assert sol.reason.startswith("joint limits: ")
    assert "J0 = 180.000 deg" in sol.reason and "[-175.0, 175.0] deg" in sol.reason
    assert model.within_limits(sol.q)


def test_solution_only_outside_limits(model, solver):
    # J0..J6 fixed: the only solution has J7 = 150 deg, beyond its 120 deg limit
    q = np.radians([10.0, 20.0, 30.0, 20.0, 40.0, 10.0, 30.0, 150.0])
    T = model.fk(q)
    sol = solver.solve(T, fixed={i: float(q[i]) for i in range(7)}, restarts=2)
    assert not sol.success
    assert sol.failure is IKFailure.JOINT_LIMITS
    assert sol.reason.startswith("joint limits: the solution found needs ")
    assert "J7 = 150.000 deg" in sol.reason and "[-120.0, 120.0] deg" in sol.reason
    assert model.within_limits(sol.q)


def test_not_converged(model):
    # one Newton step from the home pose cannot reach a goal 325 mm away, far from any singularity
    solver = IKSolver(model, max_iterations=1, restarts=0, library_size=0)
    q = np.radians([30.0, -40.0, 50.0, 60.0, -30.0, 40.0, 50.0, -20.0])
    sol = solver.solve(model.fk(q), elbow=model.elbow_angle(q), max_iterations=1, restarts=0)
    assert not sol.success
    assert sol.failure is IKFailure.NOT_CONVERGED
    assert sol.reason.startswith("iteration limit: no convergence in 1 attempts; best ")
    assert sol.iterations == 1
    assert model.within_limits(sol.q)


def stretched_q():
    """The wrist centre at the maximum reach (1087.6 mm) inside the joint limits: J1..J5 stretched."""
    return np.radians([1.909, 61.577, 33.690, 0.0, -10.462, 0.0, 17.2, 11.5])


def test_stretched_arm_is_at_the_maximum_reach(model, solver):
    q = stretched_q()
    assert solver.wrist_distance(model.fk(q)) == pytest.approx(solver.max_reach, abs=1e-6)
    assert model.elbow(q)[2] < 1e-4  # the elbow on the shoulder-wrist line


def test_singular(model, solver):
    # J0 fixed 57 deg away from the azimuth of a goal at the maximum reach: the rest of the arm
    # stretches towards it and stops at the boundary singularity
    q = stretched_q()
    sol = solver.solve(model.fk(q), j0=-1.0, restarts=3)
    assert not sol.success
    assert sol.failure is IKFailure.SINGULAR
    assert sol.reason.startswith("singular: stopped at a singular configuration (smallest singular value ")
    assert sol.q[0] == -1.0
    assert model.within_limits(sol.q)


def test_every_joint_fixed(model, solver):
    q = np.radians([10.0, 20.0, 30.0, 20.0, 40.0, 10.0, 30.0, 15.0])
    fixed = {i: float(v) for i, v in enumerate(q)}
    hit = solver.solve(model.fk(q), fixed=fixed)
    assert hit.success and hit.failure is None and hit.iterations == 0
    miss = solver.solve(model.fk(np.radians([10.0, 20.0, 30.0, 20.0, 40.0, 10.0, 30.0, 25.0])), fixed=fixed)
    assert not miss.success
    assert miss.failure is IKFailure.UNREACHABLE
    assert miss.reason.startswith("unreachable: every joint is fixed and the goal is ")
    np.testing.assert_array_equal(miss.q, q)


def test_failure_kinds_name_the_reason_words():
    assert [kind.value for kind in IKFailure] == ["unreachable", "joint limits", "singular", "iteration limit"]
    assert IKFailure.SINGULAR.reason("details") == "singular: details"


def test_solution_success_and_failure_agree():
    q = np.zeros(8)
    with pytest.raises(ValueError, match="success=True"):
        IKSolution(q, True, 0, 0.0, 0.0, failure=IKFailure.SINGULAR)
    with pytest.raises(ValueError, match="success=False"):
        IKSolution(q, False, 0, 0.0, 0.0, reason="unreachable: far")


def test_bad_arguments_raise(model, solver):
    T = model.fk(model.home)
    with pytest.raises(ValueError):
        solver.solve(np.full((4, 4), np.nan))
    with pytest.raises(ValueError):
        solver.solve(T, elbow=math.nan)
    with pytest.raises(ValueError):
        solver.solve(T, q0=np.zeros(3))
