"""The FollowJointTrajectory action end to end: rclpy ActionClient -> driver -> planner -> controller -> driver.

Goals are sent the way MoveIt sends them (a 20-point trajectory with positions, velocities and
accelerations, first point at the present state); the suite runs in fast mode (lockstep), so every
figure below is in simulated time except the round trips, which are wall time and printed.
"""

import math

import numpy as np
import pytest
from action_msgs.msg import GoalStatus
from control_msgs.action import FollowJointTrajectory
from sensor_msgs.msg import JointState
from std_srvs.srv import Trigger
from trajectory_msgs.msg import JointTrajectory, JointTrajectoryPoint

from dexter_interfaces.msg import MotionStatus
from dexter_interfaces.srv import ReadArmQ
from dexter_model import RobotModel
from fjt_client import TrajectoryClient, duration_msg, joint_tolerances, moveit_style_trajectory
from dexter_testing.client import stamp_s, wait_until
from dexter_testing.suite import ended, home_arm, motion_statuses, wait_ready
from dexter_testing.suite import move_arm_q as move_q


def go_home(client):
    home_arm(client, HOME_DEG)

MODEL = RobotModel.from_yaml("dexter")
HOME_DEG = MODEL.to_user(MODEL.home)
NAMES = MODEL.joint_names
Result = FollowJointTrajectory.Result
#: A move of every joint, well inside the speed limits over 2 s.
OFFSET = np.radians([10.0, -5.0, 8.0, 4.0, 6.0, -5.0, -7.0, 4.0])


@pytest.fixture(scope="module")
def action_client(suite, ros):
    """One action client for the module: a fresh one's first requests may cross its own discovery."""
    from dexter_testing.client import RosClient

    node = RosClient("fjt_action_client")
    wait_ready(node)
    yield TrajectoryClient(node)
    node.close()


@pytest.fixture
def fjt(action_client, client):
    wait_ready(client)
    return action_client


def goal_under_way(fjt, q0, feedback):
    """A 4 s goal from ``q0`` to ``q0 + 3 OFFSET`` (rad), once ``feedback`` feedback messages of it came."""
    run = fjt.send(fjt.goal(moveit_style_trajectory(NAMES, q0, q0 + 3 * OFFSET, 4.0)))
    wait_until(lambda: len(run.feedback) > feedback, 60, what="the goal under way")
    return run


def held_after_the_stop(states, statuses):
    """The positions (rad) from 1 s after the stop to the newest state, 2 s after it: checked at rest and holding.

    When the stop happened, in sim time: the controller's STOPPED status, not the newest state this client
    has taken, which on a loaded machine can lag the simulation by a second and more.
    """
    stopped_at = stamp_s(ended(statuses, MotionStatus.STOPPED))
    assert stopped_at > stamp_s(states[0])  # stamped with the sim time of the stop, not 0
    wait_until(lambda: stamp_s(states[-1]) > stopped_at + 2.0, 60, what="2 s of sim time")
    late = np.array([m.position for m in list(states) if stamp_s(m) > stopped_at + 1.0])
    assert np.degrees(np.ptp(late, axis=0)).max() < 0.01  # at rest and holding
    return late


def measured(client):
    return np.radians(client.call(ReadArmQ, "/dexter/read_arm_q").q)


def test_a_moveit_style_goal_succeeds_with_feedback_at_50_hz(fjt, client):
    q0 = measured(client)
    q1 = q0 + OFFSET
    run = fjt.send(fjt.goal(moveit_style_trajectory(NAMES, q0, q1, 2.0))).wait()
    assert run.accepted and run.status == GoalStatus.STATUS_SUCCEEDED, run.result.error_string
    assert run.result.error_code == Result.SUCCESSFUL and "goal reached" in run.result.error_string
    # Default goal tolerance (config: 0.002 deg per joint) met at the end; still there while holding.
    np.testing.assert_allclose(np.degrees(measured(client)), np.degrees(q1), atol=0.01)
    # What the server published (a loaded client may still be receiving it after the result).
    wait_until(lambda: len(fjt.feedback_of(run)) >= 100, 30, what="100 feedback messages of the 2 s goal")
    feedback = fjt.feedback_of(run)
    stamps = np.array([f.header.stamp.sec + 1e-9 * f.header.stamp.nanosec for f in feedback])
    rate = (len(stamps) - 1) / (stamps[-1] - stamps[0])
    assert rate >= 20.0 and np.diff(stamps).max() <= 0.05 + 1e-9
    # The action client delivered the same messages, in order, as far as it got before the result.
    assert [f.header.stamp for f in run.feedback] == [f.header.stamp for f in feedback[:len(run.feedback)]]
    for f in feedback:
        assert list(f.joint_names) == NAMES
        np.testing.assert_allclose(np.subtract(f.desired.positions, f.actual.positions), f.error.positions,
                                   atol=1e-12)
    # The reference passes through the given points: the last desired equals the goal.
    wait_until(lambda: np.allclose(fjt.feedback_of(run)[-1].desired.positions, q1, atol=1e-9), 30,
               what="the last feedback, at the goal")
    print(f"\nFollowJointTrajectory: accept round trip {run.accept_round_trip_ms:.1f} ms (wall), 2 s trajectory "
          f"-> result after {run.result_round_trip_ms:.0f} ms (wall, fast mode), feedback {rate:.1f} Hz of sim "
          f"time ({len(stamps)} messages)")


def test_a_goal_for_some_joints_in_any_order_holds_the_others(fjt, client):
    q0 = measured(client)
    names = ["J3", "J1"]
    goal = q0[[3, 1]] + np.radians([-6.0, 4.0])
    run = fjt.send(fjt.goal(moveit_style_trajectory(names, q0[[3, 1]], goal, 1.5))).wait()
    assert run.status == GoalStatus.STATUS_SUCCEEDED, run.result.error_string
    q = measured(client)
    np.testing.assert_allclose(np.degrees(q[[3, 1]]), np.degrees(goal), atol=0.01)
    others = [0, 2, 4, 5, 6, 7]
    np.testing.assert_allclose(np.degrees(q[others]), np.degrees(q0[others]), atol=0.005)
    go_home(client)


def test_a_tight_path_tolerance_aborts_naming_the_joint(fjt, client):
    q0 = measured(client)
    run = fjt.send(fjt.goal(moveit_style_trajectory(NAMES, q0, q0 + OFFSET, 1.5),
                            path_tolerance=joint_tolerances(["J0"], position=1e-5))).wait()
    assert run.status == GoalStatus.STATUS_ABORTED
    assert run.result.error_code == Result.PATH_TOLERANCE_VIOLATED
    assert "J0 tracking error" in run.result.error_string and "> 0.000573 deg" in run.result.error_string
    go_home(client)


def test_an_unreachable_goal_tolerance_aborts_after_the_goal_time(fjt, client):
    q0 = measured(client)
    statuses = motion_statuses(client)
    # 1e-9 rad is below the encoder resolution (3e-6 rad): never met.
    run = fjt.send(fjt.goal(moveit_style_trajectory(NAMES, q0, q0 + OFFSET / 2, 1.0),
                            goal_tolerance=joint_tolerances(["J2"], position=1e-9),
                            goal_time_tolerance=0.3)).wait()
    assert run.status == GoalStatus.STATUS_ABORTED
    assert run.result.error_code == Result.GOAL_TOLERANCE_VIOLATED
    assert "0.300 s after the trajectory's end" in run.result.error_string
    assert "J2 position error" in run.result.error_string and "> 5.73e-08 deg" in run.result.error_string
    aborted = ended(statuses, MotionStatus.ABORTED)
    assert aborted.error_code == MotionStatus.GOAL_TOLERANCE_VIOLATED
    first = [s for s in statuses if s.motion_id == aborted.motion_id and s.state == MotionStatus.EXECUTING][0]
    # It ended 1.0 s (trajectory) + 0.3 s (goal time) after it started, within two state periods.
    assert stamp_s(aborted) - stamp_s(first) == pytest.approx(1.3, abs=0.01)
    go_home(client)


def test_unchecked_tolerances_succeed_at_the_end_of_the_trajectory(fjt, client):
    q0 = measured(client)
    statuses = motion_statuses(client)
    run = fjt.send(fjt.goal(moveit_style_trajectory(NAMES, q0, q0 + OFFSET, 1.5),
                            path_tolerance=joint_tolerances(NAMES, position=-1),
                            goal_tolerance=joint_tolerances(NAMES, position=-1, velocity=-1))).wait()
    assert run.status == GoalStatus.STATUS_SUCCEEDED, run.result.error_string
    done = ended(statuses, MotionStatus.SUCCEEDED)
    first = [s for s in statuses if s.motion_id == done.motion_id and s.state == MotionStatus.EXECUTING][0]
    # Nothing to wait for: success at the first state at or after the end (1.5 s), not after settling.
    assert 1.5 - 1e-9 <= stamp_s(done) - stamp_s(first) <= 1.5 + 0.0041
    go_home(client)


def test_a_new_goal_preempts_the_running_one_without_a_jump(fjt, client):
    states = client.collect(JointState, "/dexter/joint_states")
    q0 = measured(client)
    first = goal_under_way(fjt, q0, 40)
    # The second goal starts where the arm is: its only point at 2 s (reached from the measured state).
    q_home = MODEL.home
    second_trajectory = JointTrajectory(joint_names=NAMES, points=[JointTrajectoryPoint(
        positions=q_home.tolist(), time_from_start=duration_msg(3.0))])
    second = fjt.send(fjt.goal(second_trajectory)).wait()
    first.wait()
    assert first.status == GoalStatus.STATUS_ABORTED
    assert first.result.error_code == Result.INVALID_GOAL and "preempted" in first.result.error_string
    assert second.status == GoalStatus.STATUS_SUCCEEDED, second.result.error_string
    np.testing.assert_allclose(measured(client), q_home, atol=math.radians(0.01))
    positions = np.array([m.position for m in states])
    # 4 ms between states and joint speeds below 60 deg/s: no step above 0.3 deg, also at the switch.
    assert np.degrees(np.abs(np.diff(positions, axis=0))).max() < 0.3


def test_cancel_is_a_controlled_stop(fjt, client):
    states = client.collect(JointState, "/dexter/joint_states")
    statuses = motion_statuses(client)
    q0 = measured(client)
    run = goal_under_way(fjt, q0, 60)
    response = fjt.cancel(run)
    assert len(response.goals_canceling) == 1
    run.wait()
    assert run.status == GoalStatus.STATUS_CANCELED
    assert run.result.error_code == Result.SUCCESSFUL and "controlled stop" in run.result.error_string
    late = held_after_the_stop(states, statuses)
    travelled = np.abs(late[-1] - q0)
    assert np.all(travelled < 3 * np.abs(OFFSET) - math.radians(1.0))  # stopped short of the goal
    go_home(client)


def test_a_late_cancel_of_a_preempted_goal_leaves_the_newer_one_and_its_own_cancel_stops_it(fjt, client):
    states = client.collect(JointState, "/dexter/joint_states")
    statuses = motion_statuses(client)
    q0 = measured(client)
    first = goal_under_way(fjt, q0, 40)
    # Its only point at 6 s: reached from wherever the arm is.
    target = q0 - 2 * OFFSET
    second = fjt.send(fjt.goal(JointTrajectory(joint_names=NAMES, points=[_point(target, 6.0)])))
    assert first.wait().status == GoalStatus.STATUS_ABORTED and "preempted" in first.result.error_string
    wait_until(lambda: len(second.feedback) > 20, 60, what="the second goal under way")
    # The preempted goal has ended: its cancel finds nothing to cancel, and the second goal goes on.
    assert len(fjt.cancel(first).goals_canceling) == 0
    seen = len(second.feedback)
    wait_until(lambda: len(second.feedback) > seen + 20, 60, what="the second goal going on after the late cancel")
    assert not second.done.is_set()
    assert len(fjt.cancel(second).goals_canceling) == 1
    assert second.wait().status == GoalStatus.STATUS_CANCELED, second.result.error_string
    assert second.result.error_code == Result.SUCCESSFUL and "controlled stop" in second.result.error_string
    late = held_after_the_stop(states, statuses)
    # The second goal's motion (the newest) was stopped.
    assert ended(statuses, MotionStatus.STOPPED).motion_id == max(s.motion_id for s in statuses)
    assert np.degrees(np.abs(late[-1] - target)).max() > 1.0  # short of the second goal's target
    go_home(client)


def _point(positions, t, velocities=(), accelerations=()):
    return JointTrajectoryPoint(positions=list(map(float, positions)), velocities=list(velocities),
                                accelerations=list(accelerations), time_from_start=duration_msg(t))


def refused_goals(q0):
    """(description, trajectory, expected error code, text the error_string must contain)."""
    out = q0.copy()
    out[2] = math.radians(125.0)
    fast = np.zeros(8)
    fast[4] = math.radians(50.0)
    strong = np.zeros(8)
    strong[6] = math.radians(130.0)
    far = q0 + np.radians([0, 0, 0, 2.0, 0, 0, 0, 0])
    nan = q0.copy()
    nan[5] = math.nan
    old = JointTrajectory(joint_names=NAMES, points=[_point(q0, 0.0), _point(q0 + OFFSET, 1.0)])
    old.header.stamp.nanosec = 1  # starts 1 ns after 0: over long ago in sim time
    return [
        ("unknown joint", JointTrajectory(joint_names=NAMES[:7] + ["elbow"], points=[_point(q0, 1.0)]),
         Result.INVALID_JOINTS, "unknown joint 'elbow'"),
        ("repeated joint", JointTrajectory(joint_names=["J1", "J1"], points=[_point(q0[:2], 1.0)]),
         Result.INVALID_JOINTS, "'J1' appears twice"),
        ("times not increasing", JointTrajectory(joint_names=NAMES, points=[
            _point(q0, 0.0), _point(q0 + OFFSET, 1.0), _point(q0 + OFFSET, 1.0)]),
         Result.INVALID_GOAL, "point 2: time_from_start 1 s is not after point 1"),
        ("position out of limits", JointTrajectory(joint_names=NAMES, points=[_point(q0, 0.0), _point(out, 2.0)]),
         Result.INVALID_GOAL, "point 1: J2 position 125.000 deg outside its limits [-120.000 deg, 120.000 deg]"),
        ("speed above the limit", JointTrajectory(joint_names=NAMES, points=[
            _point(q0, 0.0, np.zeros(8)), _point(q0 + OFFSET, 1.0, fast), _point(q0 + 2 * OFFSET, 2.0, np.zeros(8))]),
         Result.INVALID_GOAL, "point 1: J4 speed 50.000 deg/s above its limit 45.000 deg/s"),
        ("acceleration above the limit", JointTrajectory(joint_names=NAMES, points=[
            _point(q0, 0.0, np.zeros(8), np.zeros(8)), _point(q0 + OFFSET, 1.0, np.zeros(8), strong)]),
         Result.INVALID_GOAL, "point 1: J6 acceleration 130.000 deg/s^2 above its limit 120.000 deg/s^2"),
        ("start away from the arm", JointTrajectory(joint_names=NAMES, points=[_point(far, 0.0), _point(q0, 1.0)]),
         Result.INVALID_GOAL, "point 0 (at time 0): J3 is 2.000 deg from the measured position"),
        ("not finite", JointTrajectory(joint_names=NAMES, points=[_point(nan, 1.0)]),
         Result.INVALID_GOAL, "point 0: positions[5] is not finite"),
        ("no points", JointTrajectory(joint_names=NAMES), Result.INVALID_GOAL, "no points"),
        ("stamp of a trajectory over", old, Result.OLD_HEADER_TIMESTAMP, "the trajectory ended"),
    ]


def test_each_refusal_names_point_joint_and_limit_and_nothing_moves(fjt, client):
    q0 = measured(client)
    for description, trajectory, code, text in refused_goals(q0):
        run = fjt.send(fjt.goal(trajectory)).wait()
        assert run.status == GoalStatus.STATUS_ABORTED, description
        assert run.result.error_code == code, (description, run.result.error_string)
        assert text in run.result.error_string, (description, run.result.error_string)
    bad_tolerance = fjt.send(fjt.goal(moveit_style_trajectory(NAMES, q0, q0 + OFFSET, 1.5),
                                      path_tolerance=joint_tolerances(["J9"], position=0.1))).wait()
    assert bad_tolerance.result.error_code == Result.INVALID_JOINTS
    assert "path_tolerance names unknown joint 'J9'" in bad_tolerance.result.error_string
    negative = fjt.send(fjt.goal(moveit_style_trajectory(NAMES, q0, q0 + OFFSET, 1.5),
                                 goal_tolerance=joint_tolerances(["J1"], position=-0.5))).wait()
    assert negative.result.error_code == Result.INVALID_GOAL and "-0.5" in negative.result.error_string
    np.testing.assert_allclose(measured(client), q0, atol=math.radians(0.005))
    print(f"\nrefused goal: result round trip {run.result_round_trip_ms:.1f} ms (wall)")


def test_a_refused_goal_leaves_the_running_goal_alone(fjt, client):
    q0 = measured(client)
    running = fjt.send(fjt.goal(moveit_style_trajectory(NAMES, q0, q0 + OFFSET, 2.0)))
    wait_until(lambda: len(running.feedback) > 10, 60, what="the goal under way")
    refused = fjt.send(fjt.goal(JointTrajectory(joint_names=["J9"], points=[_point([0.0], 1.0)]))).wait()
    assert refused.result.error_code == Result.INVALID_JOINTS
    assert running.wait().status == GoalStatus.STATUS_SUCCEEDED, running.result.error_string
    go_home(client)


def test_goals_and_dexter_services_refuse_each_other_while_busy(fjt, client):
    q0 = measured(client)
    run = fjt.send(fjt.goal(moveit_style_trajectory(NAMES, q0, q0 + OFFSET, 2.0)))
    wait_until(lambda: len(run.feedback) > 5, 60, what="the goal under way")
    response = move_q(client, HOME_DEG)
    assert not response.success and "busy" in response.message
    assert run.wait().status == GoalStatus.STATUS_SUCCEEDED, run.result.error_string

    assert move_q(client, HOME_DEG + [30.0, 0, 0, 0, 0, 0, 0, 0], velocity=0.5, wait=False).success
    # Its only point at 2 s: reached from wherever the arm is (no start tolerance to meet while it moves).
    refused = fjt.send(fjt.goal(JointTrajectory(joint_names=NAMES, points=[_point(q0, 2.0)]))).wait()
    assert refused.status == GoalStatus.STATUS_ABORTED
    assert refused.result.error_code == MotionStatus.BUSY and "busy" in refused.result.error_string
    client.call(Trigger, "/dexter/stop")
    go_home(client)


def test_the_stop_service_ends_a_goal(fjt, client):
    q0 = measured(client)
    run = fjt.send(fjt.goal(moveit_style_trajectory(NAMES, q0, q0 + 2 * OFFSET, 3.0)))
    wait_until(lambda: len(run.feedback) > 20, 60, what="the goal under way")
    assert client.call(Trigger, "/dexter/stop").success
    run.wait()
    assert run.status == GoalStatus.STATUS_ABORTED
    assert run.result.error_code == MotionStatus.STOPPED_BY_REQUEST and "stop service" in run.result.error_string
    go_home(client)


def test_a_preempting_goal_the_planner_refuses_stops_the_arm_in_a_controlled_way(fjt, client):
    states = client.collect(JointState, "/dexter/joint_states")
    statuses = motion_statuses(client)
    q0 = measured(client)
    first = goal_under_way(fjt, q0, 40)
    # Valid points, but the cubic through them leaves J7's limit after the first one: the planner refuses.
    edge = MODEL.home.copy()
    edge[7] = MODEL.limits.upper[7]
    up = np.zeros(8)
    up[7] = 0.5
    second = fjt.send(fjt.goal(JointTrajectory(joint_names=NAMES, points=[
        _point(edge, 2.0, up), _point(MODEL.home, 4.0, np.zeros(8))]))).wait()
    assert first.wait().result.error_code == Result.INVALID_GOAL and "preempted" in first.result.error_string
    assert second.status == GoalStatus.STATUS_ABORTED and second.result.error_code == Result.INVALID_GOAL
    assert "between points 0 and 1 takes J7 to" in second.result.error_string
    held_after_the_stop(states, statuses)
    positions = np.array([m.position for m in states])
    assert np.degrees(np.abs(np.diff(positions, axis=0))).max() < 0.3  # no jump
    go_home(client)
