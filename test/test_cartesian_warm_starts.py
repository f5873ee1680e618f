"""Warm starts along a Cartesian path: predicted starts, reused kinematics, the goal check's restarts."""

import math

import numpy as np
import pytest

from dexter_model import RobotModel
from dexter_planner.cartesian import CartesianLine
from dexter_planner.ik import IKSolver
from dexter_planner.path import SelfMotion, follow_path
from dexter_planner.planning import PlannerSettings, plan_cartesian_move

MODEL = RobotModel.from_yaml("dexter")
SETTINGS = PlannerSettings.from_config(MODEL.config)
Q_DEG = [0.0, 30.0, 60.0, 30.0, 60.0, 20.0, 45.0, 10.0]
OFFSET_M = np.array([0.06, -0.04, 0.05])


@pytest.fixture(scope="module")
def ik():
    return IKSolver(MODEL)


def line_from(q):
    """A 88 mm, 20 deg line from the pose of ``q`` and its path solve (move_arm_c, or c7 with ``j0``)."""
    T0 = MODEL.fk(q)
    T1 = T0.copy()
    T1[:3, 3] += OFFSET_M
    c, s = math.cos(math.radians(20.0)), math.sin(math.radians(20.0))
    T1[:3, :3] = np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]]) @ T0[:3, :3]
    return CartesianLine(T0[:3, 3], T0[:3, :3], T1[:3, 3], T1[:3, :3], 0.2, 1.0)


def recorded_path(ik, q, free, j0=None):
    """follow_path over 41 samples of the line, with the warm start of every solve recorded."""
    line, elbow = line_from(q), MODEL.elbow_angle(q)
    warm_starts = []

    def solve(s, q_warm):
        warm_starts.append((s, np.array(q_warm)))
        return ik.solve(line.pose_rows(s), elbow=elbow, q0=q_warm, j0=j0, restarts=0)

    path = follow_path(MODEL, ik, solve, np.linspace(0.0, 1.0, 41), q, math.radians(3.0), 12, free)
    assert path.success, path.reason
    assert path.inserted == 0
    return path, warm_starts


def test_pose_rows_is_pose_at_as_lists():
    line = line_from(np.radians(Q_DEG))
    for s in (0.0, 0.25, 0.7, 1.0):
        assert np.abs(np.array(line.pose_rows(s)) - line.pose_at(s)).max() <= 1e-15


def test_without_a_redundant_joint_each_solve_starts_on_the_line_through_the_last_two_samples(ik):
    q = np.radians(Q_DEG)
    path, warm = recorded_path(ik, q, list(range(1, MODEL.n)), j0=float(q[0]))
    assert np.array_equal(warm[0][1], q)  # nothing to extrapolate from yet
    for k in range(2, path.s.size):
        s, start = warm[k - 1]
        expected = path.positions[k - 1] + (path.positions[k - 1] - path.positions[k - 2]) * (
            (s - path.s[k - 1]) / (path.s[k - 1] - path.s[k - 2]))
        assert np.allclose(start, expected, rtol=0.0, atol=1e-15)


def test_with_a_redundant_joint_the_prediction_leaves_out_the_self_motion(ik):
    q = np.radians(Q_DEG)
    free = list(range(MODEL.n))
    path, warm = recorded_path(ik, q, free)
    sweep = SelfMotion(ik.kernel, free, 1.0, 1.0)
    for k in range(2, path.s.size):
        move = warm[k - 1][1] - path.positions[k - 1]
        null = sweep.direction(path.positions[k - 1])
        # the line through the last two samples has a self-motion part of 2e-3 of its length on this
        # line; the prediction keeps what the Jacobian of the last step (a hundredth of a degree away)
        # leaves of it
        assert abs(float(move @ null)) <= 1e-4 * np.linalg.norm(move)
        assert np.linalg.norm(move) > 0.0


def test_predicted_motion_moves_the_task_as_the_given_motion_does_without_its_self_motion(ik):
    q = np.radians(Q_DEG).tolist()  # every joint inside the inner 80 % of its range: no null-space push
    free = list(range(MODEL.n))
    dq = np.radians([0.5, -0.3, 0.2, 0.4, 0.1, -0.2, 0.3, 0.6])
    fresh = IKSolver(MODEL, library_size=0).newton  # no step taken yet: a Jacobian built at q
    assert fresh.null_motion(q, free, 1.0) is None
    moved = fresh.predicted_motion(q, dq, free)
    null = SelfMotion(ik.kernel, free, 1.0, 1.0).direction(q)
    assert abs(float(moved @ null)) <= 1e-9
    # the minimum-norm motion with the same task motion: dq less its self-motion part
    assert np.abs(moved - (dq - (dq @ null) * null)).max() <= 1e-6


def test_predicted_motion_near_a_limit_has_the_self_motion_of_a_newton_step(ik):
    q_deg = list(Q_DEG)
    q_deg[3] = 110.0  # J3 in the outer 20 % of its range: the null-space motion pushes it back
    q = np.radians(q_deg).tolist()
    free = list(range(MODEL.n))
    dq = np.radians([0.5, -0.3, 0.2, 0.4, 0.1, -0.2, 0.3, 0.6])
    newton = IKSolver(MODEL, library_size=0).newton
    moved = newton.predicted_motion(q, dq, free)
    null = SelfMotion(ik.kernel, free, 1.0, 1.0).direction(q)
    O, Z, _, p = ik.kernel.frames(q)
    _, offset, gS, gE, gW = ik.kernel.elbow_terms(O)
    J = np.array(ik.kernel.jacobian_elbow(O, Z, p, gS, gE, gW, offset)).T
    z = np.array(newton.null_motion(q, free, float(np.sum((J @ dq) ** 2))))
    assert z[3] < 0.0 and np.count_nonzero(z) == 1
    assert np.abs(J @ moved - J @ dq).max() <= 1e-6 * np.abs(J @ dq).max()
    # the self-motion part is that of z, as in the Newton step z + J^+ (e - J z)
    assert float(moved @ null) == pytest.approx(float(z @ null), rel=1e-6)
    assert abs(float(z @ null)) > 1e-3 * np.linalg.norm(dq)


def test_an_attempt_from_where_the_last_one_ended_gives_the_same_result_as_a_fresh_one(ik):
    q = np.radians(Q_DEG)
    line = line_from(q)
    elbow = MODEL.elbow_angle(q)
    along = IKSolver(MODEL, library_size=0)
    first = along.solve(line.pose_at(0.5), elbow=elbow, q0=q, restarts=0)
    assert first.success
    reused = along.solve(line.pose_at(0.55), elbow=elbow, q0=first.q, restarts=0)
    cold = IKSolver(MODEL, library_size=0).solve(line.pose_at(0.55), elbow=elbow, q0=first.q, restarts=0)
    assert reused.success and cold.success
    assert np.array_equal(reused.q, cold.q)
    assert reused.iterations == cold.iterations
    assert reused.position_residual_mm == cold.position_residual_mm


def test_the_goal_check_makes_goal_restarts_random_restarts(ik):
    calls = []

    class Recording:
        """The solver, with the restarts of every solve recorded."""

        def __getattr__(self, name):
            return getattr(ik, name)

        def solve(self, *args, **kwargs):
            calls.append(kwargs.get("restarts"))
            return ik.solve(*args, **kwargs)

    q = np.radians(Q_DEG)
    goal = MODEL.fk(q)
    goal[:3, 3] += OFFSET_M
    plan = plan_cartesian_move(MODEL, Recording(), q, goal, MODEL.elbow_angle(q), 1.0, settings=SETTINGS)
    assert plan.success, plan.reason
    assert SETTINGS.goal_restarts == 10
    assert calls[0] == SETTINGS.goal_restarts
    assert set(calls[1:]) == {0}  # the samples along the path: warm solves only


def test_with_duration_is_the_line_built_with_that_duration():
    T0 = MODEL.fk(np.radians(Q_DEG))
    T1 = MODEL.fk(np.radians(Q_DEG) + 0.1)
    line = CartesianLine(T0[:3, 3], T0[:3, :3], T1[:3, 3], T1[:3, :3], 0.2, 1.0)
    longer = line.with_duration(2.0 * line.duration)
    built = CartesianLine(T0[:3, 3], T0[:3, :3], T1[:3, 3], T1[:3, :3], 0.2, 1.0, duration=2.0 * line.duration)
    assert longer.duration == built.duration and line.duration < longer.duration
    ts = np.linspace(0.0, longer.duration, 7)
    assert np.array_equal(longer.sample_many(ts).p, built.sample_many(ts).p)
    assert np.array_equal(longer.sample_many(ts).R, built.sample_many(ts).R)
    with pytest.raises(ValueError):
        line.with_duration(0.5 * line.duration)
