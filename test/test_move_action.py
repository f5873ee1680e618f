"""The MoveArm action /dexter/move_arm end to end: goals, feedback, cancel, error codes."""

import numpy as np
import pytest
from action_msgs.msg import GoalStatus
from sensor_msgs.msg import JointState
from std_srvs.srv import Trigger

from dexter_interfaces.action import MoveArm
from dexter_interfaces.msg import MotionStatus
from dexter_interfaces.srv import MoveArmQ
from dexter_model import RobotModel
from dexter_testing.client import stamp_s, wait_until
from dexter_testing.processes import NodeProcess
from dexter_testing.suite import ended, read_c, read_q
from move_arm_client import ActionCaller, goal_q

MODEL = RobotModel.from_yaml("dexter")
HOME_DEG = MODEL.to_user(MODEL.home)

Goal, Result = MoveArm.Goal, MoveArm.Result


@pytest.fixture
def action(suite, client):
    suite.wait_ready(client)
    return ActionCaller(client)


def go_home(action):
    status, result, _ = action.run(goal_q(HOME_DEG))
    assert result.success, result.message


def test_joint_goal_reports_progress_and_reaches_the_target(action):
    target = HOME_DEG + [15.0, -10.0, 10.0, 5.0, -10.0, 8.0, -12.0, 20.0]
    status, result, feedback = action.run(goal_q(target))
    assert status == GoalStatus.STATUS_SUCCEEDED
    assert result.success and result.error_code == Result.SUCCESS and "goal reached" in result.message
    np.testing.assert_allclose(result.q, target, atol=0.01)
    assert len(result.joint_error) == 8 and max(abs(e) for e in result.joint_error) < 0.01
    assert result.position_error < 0.1 and result.orientation_error < 0.01 and abs(result.elbow_error) < 0.01
    assert 0.0 < result.max_tracking_error < 2.0
    progress = [f.progress for f in feedback]
    assert len(progress) >= 3 and progress == sorted(progress) and progress[-1] == pytest.approx(1.0)
    remaining = [f.time_remaining for f in feedback]
    assert remaining == sorted(remaining, reverse=True) and remaining[0] > 0.1
    # Feedback carries the measured state in Dexter units: joints between start and target, FK pose.
    middle = feedback[len(feedback) // 2]
    assert np.all(np.minimum(HOME_DEG, target) - 0.5 <= middle.q) and np.all(middle.q <= np.maximum(HOME_DEG, target) + 0.5)
    np.testing.assert_allclose(middle.p, MODEL.pose(MODEL.from_user(middle.q)), atol=1e-6)
    assert middle.elbow == pytest.approx(np.degrees(MODEL.elbow_angle(MODEL.from_user(middle.q))), abs=1e-6)
    assert max(f.max_tracking_error for f in feedback) <= result.max_tracking_error + 1e-9
    go_home(action)


def test_cartesian_goals_reach_the_pose(action, client):
    p0, elbow0 = read_c(client)
    goal = Goal(mode=Goal.MODE_C, target=(p0 + [-40.0, -50.0, 80.0, 5.0, -5.0, 5.0]).tolist(), elbow=elbow0 + 3.0,
                velocity=1.0)
    status, result, feedback = action.run(goal)
    assert status == GoalStatus.STATUS_SUCCEEDED, result.message
    assert result.position_error < 0.05 and result.orientation_error < 0.01 and abs(result.elbow_error) < 0.1
    assert list(result.joint_error) == [] and feedback
    j0 = HOME_DEG[0] + 10.0
    goal = Goal(mode=Goal.MODE_C7, target=p0.tolist(), elbow=elbow0, j0=j0, velocity=1.0)
    status, result, _ = action.run(goal)
    assert status == GoalStatus.STATUS_SUCCEEDED, result.message
    assert result.q[0] == pytest.approx(j0, abs=0.01) and result.position_error < 0.05
    go_home(action)


@pytest.mark.parametrize("goal, words", [
    (goal_q(HOME_DEG + [0, 0, 0, 0, 0, 0, 0, 130.0]), ["J7", "[-120.0, 120.0]"]),
    (Goal(mode=Goal.MODE_Q, target=[0.0] * 7, velocity=0.5), ["8 joint angles, got 7"]),
    (goal_q(HOME_DEG, velocity=0.0), ["velocity", "(0, 1]"]),
    (Goal(mode=Goal.MODE_C7, target=[500.0, -600, 0, 75, 90, 90], elbow=90.0, j0=180.0, velocity=0.5),
     ["J0 limits [-175.0, 175.0]"]),
    (Goal(mode=9, target=[0.0] * 8), ["mode 9 unknown"]),
])
def test_bad_goals_end_at_once_with_invalid_goal_and_nothing_moves(action, client, goal, words):
    before = read_q(client)
    status, result, feedback = action.run(goal)
    assert status == GoalStatus.STATUS_ABORTED and result.error_code == Result.ERROR_INVALID_GOAL
    assert not result.success and all(w in result.message for w in words), result.message
    assert feedback == []
    np.testing.assert_allclose(read_q(client), before, atol=0.005)


def test_unreachable_pose_is_rejected_by_the_planner(action, client):
    before = read_q(client)
    goal = Goal(mode=Goal.MODE_C, target=[2000.0, 0, 0, 0, 90, 0], elbow=0.0, velocity=0.5)
    status, result, _ = action.run(goal)
    assert result.error_code == Result.ERROR_REJECTED and "unreachable" in result.message
    np.testing.assert_allclose(read_q(client), before, atol=0.005)


def test_cancel_stops_the_arm_and_it_holds(action, client):
    states = client.collect(JointState, "/dexter/joint_states")
    statuses = client.collect(MotionStatus, "/dexter/motion_status")
    handle, feedback = action.send(goal_q(HOME_DEG + [60.0, 0, 0, 0, 0, 0, 0, 0], velocity=0.5))
    wait_until(lambda: any(f.progress > 0.2 for f in feedback), 60, what="progress")
    cancel = client.in_spin_thread(handle.cancel_goal_async)
    wait_until(cancel.done, 30, what="cancel response")
    assert len(cancel.result().goals_canceling) == 1
    status, result = action.result(handle)
    assert status == GoalStatus.STATUS_CANCELED and result.error_code == Result.ERROR_CANCELED
    assert "controlled stop" in result.message
    # The STOPPED status carries the sim time of the stop; the newest state this client has taken can lag it.
    stopped_at = stamp_s(ended(statuses, MotionStatus.STOPPED))
    assert stopped_at > stamp_s(states[0])
    wait_until(lambda: stamp_s(states[-1]) > stopped_at + 1.5, 60, what="1.5 s of sim time")
    late = np.degrees([m.position[0] for m in states if stamp_s(m) > stopped_at + 1.0])
    assert np.ptp(late) < 0.01 and late[-1] < HOME_DEG[0] + 59.0
    go_home(action)


def test_a_goal_while_a_service_move_runs_is_refused_busy(action, client):
    first = client.call(MoveArmQ, "/dexter/move_arm_q",
                        MoveArmQ.Request(q=(HOME_DEG + [30.0, 0, 0, 0, 0, 0, 0, 0]).tolist(), velocity=0.5, wait=False))
    assert first.success, first.message
    status, result, _ = action.run(goal_q(HOME_DEG))
    assert result.error_code == Result.ERROR_BUSY and "busy" in result.message
    client.call(Trigger, "/dexter/stop")
    go_home(action)


def test_the_stop_service_ends_a_goal_as_stopped(action, client):
    handle, feedback = action.send(goal_q(HOME_DEG + [-50.0, 0, 0, 0, 0, 0, 0, 0], velocity=0.5))
    wait_until(lambda: any(f.progress > 0.1 for f in feedback), 60, what="progress")
    assert client.call(Trigger, "/dexter/stop").success
    status, result = action.result(handle)
    assert status == GoalStatus.STATUS_ABORTED and result.error_code == Result.ERROR_STOPPED
    go_home(action)


def test_without_planner_and_controller_a_goal_ends_with_node_missing(suite, client):
    # A driver of its own in another namespace: the suite's planner and controller do not serve it.
    lonely = NodeProcess("dexter_driver", {"mode": "fast", "fast_idle_rtf": 1.0},
                         extra_args=("--ros-args", "-r", "__ns:=/lonely"))
    try:
        caller = ActionCaller(client, "/lonely/move_arm")
        # Nothing can move without planner and controller: the goal may be sent twice.
        status, result, _ = caller.run(goal_q(HOME_DEG), retry=True)
        assert result.error_code == Result.ERROR_NODE_MISSING and "planner not running" in result.message
    finally:
        assert lonely.stop() == 0, lonely.output()
