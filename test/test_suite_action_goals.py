"""Several MoveArm goals at once, and foreign statuses during a goal.

One motion runs at a time: a goal sent while another runs ends at once with ``ERROR_BUSY``, and the
running goal must not notice it. A cancel of the running goal stops exactly its motion, whatever goals
came and went meanwhile. A goal's feedback and result come only from the motion statuses the driver
accepted: a foreign status with the running motion's id that the driver drops never shows in them.
The suite runs in fast mode: every figure below is in simulated time.
"""

import math

import numpy as np
import pytest
from action_msgs.msg import GoalStatus
from diagnostic_msgs.msg import DiagnosticArray
from sensor_msgs.msg import JointState

from dexter_common import topics
from dexter_interfaces.action import MoveArm
from dexter_interfaces.msg import MotionStatus
from dexter_model import RobotModel
from dexter_testing.client import drop_counts, newest_diagnostic_values, stamp_ns, stamp_s, wait_until
from dexter_testing.suite import ended, home_arm, motion_statuses
from move_arm_client import ActionCaller, goal_q

MODEL = RobotModel.from_yaml("dexter")
HOME_DEG = MODEL.to_user(MODEL.home)
Result = MoveArm.Result
#: Goal A: J0 90 deg away at velocity 0.3 (7.5 deg/s), about 12 s: the other goals and the cancel come while it runs.
FAR_DEG = HOME_DEG + [90.0, 0, 0, 0, 0, 0, 0, 0]
#: The targets of the goals refused while A runs.
OTHER_DEG = (HOME_DEG + [-20.0, 0, 0, 0, 0, 0, 0, 0], HOME_DEG + [0, 10.0, 0, 0, 0, 0, 0, 0])
#: Tracking error of a spoofed status, rad: far above anything the controller reports (below 2 deg).
SPOOFED_ERROR = math.radians(1000.0)


@pytest.fixture
def callers(suite, client):
    """Three MoveArm clients on the test client's node, the arm at home."""
    suite.wait_ready(client)
    home_arm(client, HOME_DEG)
    return [ActionCaller(client) for _ in range(3)]


def start_far_goal(caller):
    """Send goal A (to FAR_DEG at velocity 0.3) and wait until it moves; returns (handle, feedback list)."""
    handle, feedback = caller.send(goal_q(FAR_DEG, velocity=0.3))
    wait_until(lambda: any(f.progress > 0.05 for f in feedback), 60, what="goal A under way")
    return handle, feedback


def assert_refused_busy(caller, handle):
    status, result = caller.result(handle)
    assert status == GoalStatus.STATUS_ABORTED
    assert result.error_code == Result.ERROR_BUSY and "busy" in result.message, result.message


def assert_canceled_and_held_short(caller, handle, states, statuses):
    """Goal A canceled: it ends CANCELED, the arm stops far from A's target and stays there."""
    status, result = caller.result(handle)
    assert status == GoalStatus.STATUS_CANCELED, (status, result.message)
    assert result.error_code == Result.ERROR_CANCELED and "controlled stop" in result.message
    # The STOPPED status carries the sim time of the stop; the newest state this client has taken can lag it.
    stopped_at = stamp_s(ended(statuses, MotionStatus.STOPPED))
    wait_until(lambda: stamp_s(states[-1]) > stopped_at + 1.5, 60, what="1.5 s of sim time after the stop")
    late = np.degrees([m.position for m in list(states) if stamp_s(m) > stopped_at + 1.0])
    assert np.ptp(late, axis=0).max() < 0.01  # at rest and holding
    assert late[-1][0] < FAR_DEG[0] - 30.0  # stopped far short of A's target


def test_a_goal_canceled_after_another_was_refused_busy_stops_and_holds(callers, client):
    first, second, _ = callers
    states = client.collect(JointState, "/dexter/joint_states")
    statuses = motion_statuses(client)
    a, _ = start_far_goal(first)
    b, _ = second.send(goal_q(OTHER_DEG[0]))
    assert_refused_busy(second, b)
    assert len(first.cancel(a).goals_canceling) == 1
    assert_canceled_and_held_short(first, a, states, statuses)


@pytest.mark.parametrize("canceled", [False, True], ids=["a_reaches_its_target", "a_is_canceled"])
def test_two_goals_refused_busy_leave_the_running_goal_reporting_and_in_charge(callers, client, canceled):
    first, second, third = callers
    states = client.collect(JointState, "/dexter/joint_states")
    statuses = motion_statuses(client)
    a, feedback = start_far_goal(first)
    # B and C in flight together while A runs.
    b, _ = second.send(goal_q(OTHER_DEG[0]))
    c, _ = third.send(goal_q(OTHER_DEG[1]))
    assert_refused_busy(second, b)
    assert_refused_busy(third, c)
    seen = len(feedback)
    wait_until(lambda: len(feedback) > seen + 5, 60, what="goal A's feedback after B and C ended")
    assert feedback[-1].progress > feedback[seen - 1].progress
    if canceled:
        assert len(first.cancel(a).goals_canceling) == 1
        assert_canceled_and_held_short(first, a, states, statuses)
        return
    status, result = first.result(a)
    assert status == GoalStatus.STATUS_SUCCEEDED and result.error_code == Result.SUCCESS, result.message
    np.testing.assert_allclose(result.q, FAR_DEG, atol=0.01)
    assert 0.0 < result.max_tracking_error < 2.0


def spoofed_status(motion_id, stamp, state=MotionStatus.EXECUTING):
    """A foreign motion_status of ``motion_id`` reporting a huge tracking error, stamped ``stamp`` (ns)."""
    msg = MotionStatus(motion_id=motion_id, state=state, progress=0.5, time_remaining=1.0,
                       max_tracking_error=SPOOFED_ERROR, tracking_error=[SPOOFED_ERROR] * MODEL.n,
                       message="spoofed")
    msg.stamp.sec, msg.stamp.nanosec = divmod(int(stamp), 1_000_000_000)
    return msg


def test_a_spoofed_status_of_the_running_motion_never_reaches_its_goal(callers, client):
    action = callers[0]
    states = client.collect(JointState, "/dexter/joint_states")
    statuses = motion_statuses(client)
    diagnostics = client.collect(DiagnosticArray, "/diagnostics")
    spoofer = client.node.create_publisher(MotionStatus, "/dexter/motion_status", topics.STATUS)
    # Matched with the driver's subscription (and this client's own).
    wait_until(lambda: spoofer.get_subscription_count() >= 2, 30, what="the driver's motion_status subscription")

    def driver_drops():
        values = newest_diagnostic_values(diagnostics)
        return None if values is None else drop_counts(values, topics.MOTION_STATUS)

    wait_until(lambda: driver_drops() is not None, 30, what="the driver's diagnostics")
    before = driver_drops()
    a, feedback = start_far_goal(action)
    running = [s for s in statuses if s.state == MotionStatus.EXECUTING][0]
    newest = stamp_ns(states[-1])
    spoofs = {  # drop reason -> statuses of the running motion that the driver drops for it
        "future_stamp": spoofed_status(running.motion_id, newest + 100_000_000_000),
        "stale_stamp": spoofed_status(running.motion_id, 1),  # before the motion's request
        "unknown_state": spoofed_status(running.motion_id, stamp_ns(running), state=42),  # a plausible stamp
    }
    count = 20
    for _ in range(count):
        for msg in spoofs.values():
            spoofer.publish(msg)

    def all_dropped():
        now = driver_drops()
        return all(now.get(f"dropped motion_status {reason}", 0) >= before.get(f"dropped motion_status {reason}", 0)
                   + count for reason in spoofs)

    # Dropped as spoofs of the running motion (not as statuses of a motion that had ended): they came in time.
    wait_until(all_dropped, 30, what="the driver dropping every spoofed status")
    status, result = action.result(a)
    assert status == GoalStatus.STATUS_SUCCEEDED, result.message
    assert feedback and max(f.max_tracking_error for f in feedback) < 2.0
    assert max(max(abs(e) for e in f.tracking_error) for f in feedback) < 2.0
    assert 0.0 < result.max_tracking_error < 2.0
