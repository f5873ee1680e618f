"""A followed trajectory (FollowJointTrajectory goal) without ROS: the planner's spline and the tracker's
JTC-style tolerances, closed over the simulated driver core."""

import math

import numpy as np
import pytest

from dexter_control.dynamics import DynamicsModel
from dexter_control.tracking import Tracker
from dexter_driver.hardware.core import DriverCore
from dexter_model import RobotModel
from dexter_model.motion_state import ErrorCode, MotionState
from dexter_model.trajectory_goal import RequestedTolerances, resolve_tolerances
from dexter_planner.planning import plan_followed_trajectory
from dexter_planner.trajectory import QuinticHermite
from dexter_testing.closed_loop import run_tracker as run

MODEL = RobotModel.from_yaml("dexter")
HOME = MODEL.home
OFFSET = np.radians([10.0, -5.0, 8.0, 4.0, 6.0, -5.0, -7.0, 4.0])


def moveit_points(q0, q1, duration, count=20):
    """``count`` points of a quintic law with positions, velocities and accelerations (as MoveIt sends)."""
    times = np.linspace(0.0, duration, count)
    s = times / duration
    delta = np.asarray(q1) - q0
    Q = q0 + np.outer(10 * s**3 - 15 * s**4 + 6 * s**5, delta)
    QD = np.outer((30 * s**2 - 60 * s**3 + 30 * s**4) / duration, delta)
    QDD = np.outer((60 * s - 180 * s**2 + 120 * s**3) / duration**2, delta)
    return times, Q, QD, QDD


@pytest.fixture(scope="module")
def dynamics():
    d = DynamicsModel(MODEL)
    yield d
    d.close()


def test_the_quintic_matches_position_velocity_and_acceleration_at_every_point():
    times, Q, QD, QDD = moveit_points(HOME, HOME + OFFSET, 2.0, count=7)
    QDD[3] += 0.05  # points need not lie on one polynomial
    spline = QuinticHermite(times, Q, QD, QDD)
    for k, t in enumerate(times):
        for side in (-1e-12, 1e-12):
            q, qd, qdd = spline.sample(min(max(t + side, 0.0), times[-1]))
            np.testing.assert_allclose(q, Q[k], atol=1e-9)
            np.testing.assert_allclose(qd, QD[k], atol=1e-7)
            np.testing.assert_allclose(qdd, QDD[k], atol=1e-5)
    ts = np.linspace(0.0, 2.0, 20001)
    q, qd, qdd = spline.sample_many(ts)
    np.testing.assert_allclose(np.gradient(q, ts, axis=0)[1:-1], qd[1:-1], atol=1e-5)


def test_the_plan_passes_through_every_point_with_the_right_interpolation():
    times, Q, QD, QDD = moveit_points(HOME, HOME + OFFSET, 2.0)
    for velocities, accelerations, kind in ((QD, QDD, "quintic"), (QD, None, "cubic"), (None, None, "C2 cubic")):
        plan = plan_followed_trajectory(MODEL, times, Q, velocities, accelerations)
        assert plan.success, plan.reason
        assert plan.summary.startswith(kind) and plan.time_scale == 1.0
        for k, t in enumerate(times):
            i = int(np.argmin(np.abs(plan.times - t)))
            assert plan.times[i] == pytest.approx(t, abs=1e-12)
            np.testing.assert_allclose(plan.positions[i], Q[k], atol=1e-12)
        np.testing.assert_array_equal(plan.velocities[-1], 0.0)
        assert np.diff(plan.times).max() <= 0.01 + 1e-12


def test_a_first_point_after_time_zero_is_reached_from_the_measured_state():
    plan = plan_followed_trajectory(MODEL, [1.5], [HOME + OFFSET], q_start=HOME)
    assert plan.success, plan.reason
    np.testing.assert_allclose(plan.positions[0], HOME)
    np.testing.assert_allclose(plan.positions[-1], HOME + OFFSET)
    assert plan.duration == pytest.approx(1.5)


def test_an_interpolation_over_the_speed_limit_is_played_slower_and_one_off_the_limits_refused():
    # Positions only, 40 deg of J0 in 1.5 s: the cubic spline peaks at 1.5 x 40 / 1.5 = 40 deg/s > 25 deg/s.
    q1 = HOME + np.radians([40.0, 0, 0, 0, 0, 0, 0, 0])
    plan = plan_followed_trajectory(MODEL, [0.0, 1.5], [HOME, q1])
    assert plan.success, plan.reason
    assert plan.time_scale == pytest.approx(40.0 / 25.0, rel=1e-3) and "time-scaled" in plan.summary
    assert np.abs(plan.velocities[:, 0]).max() <= MODEL.limits.velocity[0] * (1 + 1e-6)
    # Through a point at the J7 limit with a velocity that overshoots it between the points.
    edge = HOME.copy()
    edge[7] = MODEL.limits.upper[7]
    plan = plan_followed_trajectory(MODEL, [0.0, 1.0, 2.0], [HOME, edge, HOME],
                                    np.vstack([np.zeros(8), np.r_[np.zeros(7), 0.5], np.zeros(8)]))
    assert not plan.success and plan.error_code == ErrorCode.INVALID_GOAL
    assert "between points 1 and 2 takes J7 to 120.4" in plan.reason and "outside its limits" in plan.reason


def follow(dynamics, tolerances, times, Q, QD, QDD, start_time=None):
    """Plan and track one followed trajectory on a fresh simulated arm; returns (final status, tracker)."""
    core = DriverCore(MODEL)
    try:
        plan = plan_followed_trajectory(MODEL, times, Q, QD, QDD, q_start=core.measurement().position)
        assert plan.success, plan.reason
        tr = Tracker.from_config(MODEL, dynamics)
        resolved = resolve_tolerances(tr.default_tolerances(), tolerances)
        tr.start(1, False, plan.times, plan.positions, plan.velocities, plan.accelerations, tolerances=resolved,
                 start_time=start_time)
        return run(core, tr), core.time
    finally:
        core.close()


def requested(**columns):
    base = RequestedTolerances.defaults(MODEL.n)
    return RequestedTolerances(**{**base.__dict__, **columns})


def test_default_tolerances_succeed_at_the_goal(dynamics):
    status, _ = follow(dynamics, requested(), *moveit_points(HOME, HOME + OFFSET, 2.0))
    assert status.state == MotionState.SUCCEEDED, status.message
    np.testing.assert_allclose(status.desired_position, HOME + OFFSET, atol=1e-12)


def test_a_path_velocity_tolerance_is_checked_and_names_the_joint(dynamics):
    status, _ = follow(dynamics, requested(path_velocity=np.r_[np.zeros(4), 1e-4, np.zeros(3)]),
                       *moveit_points(HOME, HOME + OFFSET, 2.0))
    assert status.state == MotionState.ABORTED and status.error_code == ErrorCode.PATH_TOLERANCE_VIOLATED
    assert status.message.startswith("path tolerance violated: J4 velocity error")


def test_an_erased_path_tolerance_lets_a_large_error_pass(dynamics):
    # Default path tolerance 2 deg: a 4 deg jump at the start aborts; erased (-1) it does not. (Within the
    # driver's max_command_jump_deg, 5 deg: the driver drops a command further off the measured position.)
    times, Q, QD, QDD = moveit_points(HOME, HOME + OFFSET, 2.0)
    jump = np.radians(4.0)
    Q[:, 1] += jump
    status, _ = follow(dynamics, requested(), times, Q, QD, QDD)
    assert status.error_code == ErrorCode.PATH_TOLERANCE_VIOLATED and "J1 tracking error" in status.message
    status, _ = follow(dynamics, requested(path_position=np.full(8, -1.0)), times, Q, QD, QDD)
    assert status.state == MotionState.SUCCEEDED, status.message


def test_a_short_goal_time_aborts_and_no_limit_waits(dynamics):
    unreachable = requested(goal_position=np.r_[1e-9, np.zeros(7)], goal_time=0.2)
    status, end = follow(dynamics, unreachable, *moveit_points(HOME, HOME + OFFSET / 2, 1.0))
    assert status.error_code == ErrorCode.GOAL_TOLERANCE_VIOLATED
    assert status.message.startswith("goal tolerance violated 0.200 s after the trajectory's end: J0 position error")
    assert end == pytest.approx(1.2, abs=0.01)
    forever = requested(goal_position=np.r_[1e-9, np.zeros(7)], goal_time=-1.0)
    with pytest.raises(AssertionError, match="did not end"):
        follow_for(dynamics, forever, 5.0, *moveit_points(HOME, HOME + OFFSET / 2, 1.0))


def follow_for(dynamics, tolerances, seconds, times, Q, QD, QDD):
    """Like :func:`follow`, but for at most ``seconds`` of sim time (``run`` raises if it does not end)."""
    core = DriverCore(MODEL)
    try:
        plan = plan_followed_trajectory(MODEL, times, Q, QD, QDD)
        tr = Tracker.from_config(MODEL, dynamics)
        tr.start(1, False, plan.times, plan.positions, plan.velocities, plan.accelerations,
                 tolerances=resolve_tolerances(tr.default_tolerances(), tolerances))
        return run(core, tr, max_steps=int(seconds * core.rate))
    finally:
        core.close()


def test_a_start_time_in_the_future_holds_the_first_point_until_then(dynamics):
    times, Q, QD, QDD = moveit_points(HOME, HOME + OFFSET, 1.5)
    status, end = follow(dynamics, requested(goal_position=np.full(8, -1.0), goal_velocity=np.full(8, -1.0)),
                         times, Q, QD, QDD, start_time=0.5)
    assert status.state == MotionState.SUCCEEDED, status.message
    # Unchecked goal: success at the first state at or after 0.5 + 1.5 s.
    assert end == pytest.approx(2.0, abs=0.005)


def test_feedback_statuses_come_every_feedback_period(dynamics):
    core = DriverCore(MODEL)
    try:
        tr = Tracker.from_config(MODEL, dynamics)
        times, Q, QD, QDD = moveit_points(HOME, HOME + OFFSET, 1.0)
        plan = plan_followed_trajectory(MODEL, times, Q, QD, QDD)
        tr.start(1, False, plan.times, plan.positions, plan.velocities, plan.accelerations,
                 tolerances=tr.default_tolerances())
        stamps = []
        for _ in range(1000):
            if core.steps % 4 == 0:
                m = core.measurement()
                command, status = tr.update(m.time, m.position, m.velocity)
                if status is not None and status.state == MotionState.EXECUTING:
                    stamps.append(m.time)
                    np.testing.assert_array_equal(status.actual_position, m.position)
                core.command(m.time, command.sample_times, command.position.ravel(), command.velocity.ravel(),
                             command.effort.ravel())
            core.step()
        # (this loop's first measurement is the initial one at 0, the later ones 1 ms before the 4 ms grid)
        assert len(stamps) > 40
        np.testing.assert_allclose(np.diff(stamps)[1:], MODEL.config["controller"]["feedback_period_s"], atol=1e-9)
    finally:
        core.close()
    assert math.isclose(tr.feedback_period, 0.02)
