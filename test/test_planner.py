"""Planner: joint and Cartesian plans (no ROS), and the node answering on its topic."""

import math

import numpy as np
import pytest

from dexter_model import RobotModel
from dexter_planner.ik import IKFailure, IKSolver
from dexter_planner.path import PathFault
from dexter_planner.planning import plan_cartesian_move, plan_joint_move
from dexter_model.trajectory import SampledTrajectory

MODEL = RobotModel.from_yaml("dexter")
REFERENCE_GOAL = np.radians([90, 30, -40, 60, 10, 45, -30, 20])


@pytest.fixture(scope="module")
def ik():
    return IKSolver(MODEL)


@pytest.mark.parametrize("profile", ["trapezoidal", "quintic"])
@pytest.mark.parametrize("ratio", [1.0, 0.5])
def test_joint_plan_respects_limits_and_ends_at_rest(profile, ratio):
    plan = plan_joint_move(MODEL, MODEL.home, REFERENCE_GOAL, ratio, profile)
    assert plan.success, plan.reason
    np.testing.assert_array_equal(plan.positions[0], MODEL.home)
    np.testing.assert_array_equal(plan.positions[-1], REFERENCE_GOAL)
    np.testing.assert_array_equal(plan.velocities[-1], 0.0)
    vmax, amax = MODEL.limits.velocity * ratio, MODEL.limits.acceleration * ratio ** 2
    assert np.all(np.abs(plan.velocities) <= vmax * (1 + 1e-9))
    assert np.all(np.abs(plan.accelerations) <= amax * (1 + 1e-9))
    assert np.all(np.diff(plan.times) > 0)


def test_half_velocity_doubles_the_duration():
    full = plan_joint_move(MODEL, MODEL.home, REFERENCE_GOAL, 1.0, "trapezoidal")
    half = plan_joint_move(MODEL, MODEL.home, REFERENCE_GOAL, 0.5, "trapezoidal")
    assert half.duration == pytest.approx(2.0 * full.duration, rel=1e-3)


def test_joint_plan_refuses_out_of_limit_goal():
    goal = MODEL.home.copy()
    goal[5] = math.radians(121.0)
    plan = plan_joint_move(MODEL, MODEL.home, goal, 1.0)
    assert not plan.success and "J5 = 121.000 deg outside [-120.0, 120.0] deg" in plan.reason
    assert plan.ik_failure is None


def line_deviation_mm(plan, T0, T1, dense=True):
    trajectory = SampledTrajectory(plan.times, plan.positions, plan.velocities, plan.accelerations)
    times = np.linspace(0.0, plan.duration, 2000) if dense else plan.times
    Q = trajectory.sample_many(times)[0]
    a, b = T0[:3, 3], T1[:3, 3]
    u = (b - a) / np.linalg.norm(b - a)
    worst = 0.0
    for q in Q:
        d = MODEL.fk(q)[:3, 3] - a
        worst = max(worst, np.linalg.norm(d - (d @ u) * u))
    return 1000.0 * worst


def test_cartesian_plan_stays_on_the_line_and_reaches_the_pose(ik):
    T0 = MODEL.fk(MODEL.home)
    T1 = T0.copy()
    T1[:3, 3] += [-0.06, -0.08, 0.12]
    elbow = MODEL.elbow_angle(MODEL.home) + math.radians(5.0)
    plan = plan_cartesian_move(MODEL, ik, MODEL.home, T1, elbow, 1.0)
    assert plan.success, plan.reason
    np.testing.assert_array_equal(plan.positions[0], MODEL.home)
    assert line_deviation_mm(plan, T0, T1) <= 0.05
    T_end = MODEL.fk(plan.positions[-1])
    assert 1000.0 * np.linalg.norm(T_end[:3, 3] - T1[:3, 3]) <= 0.01
    assert math.degrees(abs(MODEL.elbow_angle(plan.positions[-1]) - elbow)) <= 0.01
    speed = np.array([np.linalg.norm(MODEL.jacobian(q)[:3] @ qd) for q, qd in zip(plan.positions, plan.velocities)])
    assert speed.max() <= 0.2 * 1.001  # seed 001: 0.2 m/s at velocity 1.0


def test_cartesian_j0_plan_drives_j0_exactly(ik):
    T1 = MODEL.fk(MODEL.home).copy()
    T1[:3, 3] += [0.0, -0.05, 0.08]
    j0 = math.radians(12.0)
    plan = plan_cartesian_move(MODEL, ik, MODEL.home, T1, MODEL.elbow_angle(MODEL.home), 1.0, j0_goal=j0)
    assert plan.success, plan.reason
    assert plan.positions[-1, 0] == j0
    assert np.all(np.diff(plan.positions[:, 0]) >= 0.0)  # J0 follows the path's time law, monotonic


def test_cartesian_j0_plan_keeps_j0_bit_for_bit_when_j0_is_current(ik):
    T1 = MODEL.fk(MODEL.home).copy()
    T1[:3, 3] += [0.03, 0.0, 0.06]
    plan = plan_cartesian_move(MODEL, ik, MODEL.home, T1, MODEL.elbow_angle(MODEL.home), 1.0,
                               j0_goal=float(MODEL.home[0]))
    assert plan.success, plan.reason
    assert np.all(plan.positions[:, 0] == MODEL.home[0])
    assert np.all(plan.velocities[:, 0] == 0.0)


def test_unreachable_cartesian_goal_is_refused_with_reason(ik):
    T1 = np.eye(4)
    T1[:3, 3] = [2.0, 0.0, 0.0]
    plan = plan_cartesian_move(MODEL, ik, MODEL.home, T1, 0.0, 1.0)
    assert not plan.success and "unreachable" in plan.reason
    assert plan.ik_failure is IKFailure.UNREACHABLE


def test_ik_failure_along_the_line_is_reported(ik):
    # J0 driven from 101.7 to 32.3 deg: 21 mm along the line the IK on J1..J7 needs J4 beyond -120 deg
    q0 = np.radians([101.7, 8.0, -38.5, -14.8, -90.6, -72.1, 32.8, 28.3])
    q1 = np.radians([32.3, -22.3, 95.5, 92.3, 35.6, 28.9, 36.2, -21.3])
    plan = plan_cartesian_move(MODEL, ik, q0, MODEL.fk(q1), MODEL.elbow_angle(q1), 1.0, j0_goal=float(q1[0]))
    assert not plan.success
    assert plan.reason.startswith("joint limit reached at s = ") and "mm along the line" in plan.reason
    assert plan.ik_failure is IKFailure.JOINT_LIMITS and plan.path_fault is PathFault.JOINT_LIMIT
    assert "joint limits: the solution found needs J4 = " in plan.reason


def test_velocity_outside_range_is_refused(ik):
    plan = plan_cartesian_move(MODEL, ik, MODEL.home, MODEL.fk(MODEL.home), 0.0, 1.5)
    assert not plan.success and "outside (0, 1]" in plan.reason
    assert plan.ik_failure is None


def test_node_answers_a_request_with_a_valid_trajectory(ros, client):
    from trajectory_msgs.msg import JointTrajectoryPoint

    from dexter_common.conversions import seconds_to_duration, trajectory_points
    from dexter_interfaces.msg import MotionRequest, MotionStatus, PlannedTrajectory
    from dexter_testing.client import wait_until
    from dexter_testing.processes import NodeProcess

    planner = NodeProcess("dexter_planner")
    try:
        trajectories = client.collect(PlannedTrajectory, "/dexter/planned_trajectory")
        statuses = client.collect(MotionStatus, "/dexter/motion_status")
        publisher = client.publisher(MotionRequest, "/dexter/motion_request")
        wait_until(lambda: publisher.get_subscription_count() > 0, 30, what="planner subscription")
        request = MotionRequest(motion_id=7, type=MotionRequest.TYPE_JOINT, velocity=1.0,
                                start_position=MODEL.home.tolist(), goal_position=REFERENCE_GOAL.tolist())
        publisher.publish(request)
        wait_until(lambda: trajectories, 30, what="planned_trajectory")
        msg = trajectories[-1]
        assert msg.success and msg.motion_id == 7
        # The driver re-sending the same request gets the same answer again, not a new plan
        # (the message names the planning time of the first one).
        publisher.publish(request)
        wait_until(lambda: len(trajectories) >= 2, 30, what="the answer to the re-sent request")
        assert trajectories[-1] == msg
        points = msg.trajectory.points
        times = trajectory_points(msg.trajectory).times
        assert np.all(np.diff(times) > 0) and times[-1] == pytest.approx(msg.duration)
        np.testing.assert_allclose(points[0].positions, MODEL.home)
        np.testing.assert_allclose(points[-1].positions, REFERENCE_GOAL)
        assert list(msg.trajectory.joint_names) == MODEL.joint_names
        bad = MotionRequest(motion_id=8, type=MotionRequest.TYPE_JOINT, velocity=1.0,
                            start_position=MODEL.home.tolist(), goal_position=[0.0, 0, 0, 0, 0, 0, 0, 3.0])
        publisher.publish(bad)
        wait_until(lambda: any(s.motion_id == 8 for s in statuses), 30, what="refusal")
        refusal = [s for s in statuses if s.motion_id == 8][-1]
        assert refusal.state == MotionStatus.REJECTED and "J7" in refusal.message
        assert refusal.error_code == MotionStatus.INVALID_GOAL
        # A request is a re-send only when it is the same in every field: one whose trajectory differs
        # (the fields a joint move does not use) is planned again.
        followed = MotionRequest(motion_id=9, type=MotionRequest.TYPE_TRAJECTORY, start_position=MODEL.home.tolist())
        followed.trajectory.joint_names = list(MODEL.joint_names)
        followed.trajectory.points = [JointTrajectoryPoint(positions=REFERENCE_GOAL.tolist(),
                                                           time_from_start=seconds_to_duration(2.0))]
        for goal in (REFERENCE_GOAL, MODEL.home):
            followed.trajectory.points[0].positions = goal.tolist()
            seen = len(trajectories)
            publisher.publish(followed)
            wait_until(lambda: len(trajectories) > seen, 30, what="the answer to the followed trajectory")
            answer = trajectories[-1]
            assert answer.success and answer.motion_id == 9, answer.message
            np.testing.assert_allclose(answer.trajectory.points[-1].positions, goal, atol=1e-12)
    finally:
        assert planner.stop() == 0, planner.output()


def test_planner_settings_from_the_config_are_the_node_defaults():
    from dexter_planner.planning import PlannerSettings

    settings = PlannerSettings.from_config(MODEL.config)
    assert settings.sample_period_s == pytest.approx(1.0 / MODEL.config["planner"]["sample_rate_hz"])
    assert settings.default_profile == MODEL.config["planner"]["default_profile"]
    assert settings.max_cartesian_speed_m_s == MODEL.config["limits"]["max_cartesian_speed_m_s"]
    assert settings.max_angular_speed_rad_s == pytest.approx(
        math.radians(MODEL.config["limits"]["max_angular_speed_deg_s"]))
    assert settings.max_joint_step_rad == pytest.approx(math.radians(MODEL.config["planner"]["max_joint_step_deg"]))
    assert settings.final_position_tolerance_mm == MODEL.config["planner"]["final_position_tolerance_mm"]
