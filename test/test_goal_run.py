"""One action goal's run, without ROS: its cancel stops exactly its motion, whenever it comes; a goal hears
only the statuses the driver accepted; and the MoveArm error code each way a motion can end gives."""

import threading
from types import SimpleNamespace

import pytest

from dexter_common.drops import DropCounter
from dexter_driver.motions.goal_run import GoalRun
from dexter_driver.motions.motion import MotionBook
from dexter_driver.motions.move_action import Result, result_code
from dexter_driver.motions.moves import MoveRunner, Outcome, joint_goal
from dexter_interfaces.msg import MotionRequest, MotionStatus
from dexter_model import RobotModel
from dexter_model.motion_state import ErrorCode, MotionState

MODEL = RobotModel.from_yaml("dexter")


def test_a_cancel_after_the_motion_opened_names_the_motion_to_stop():
    run = GoalRun()
    assert run.opened(7) is False
    assert run.cancel() == 7 and run.cancel_requested


def test_a_cancel_before_the_motion_opened_makes_the_opener_stop_it():
    run = GoalRun()
    assert run.cancel() is None and run.cancel_requested
    assert run.opened(7) is True


def test_of_a_racing_cancel_and_open_exactly_one_stops_the_motion():
    for _ in range(200):
        run, stops, start = GoalRun(), [], threading.Barrier(2)

        def cancel():
            start.wait()
            motion_id = run.cancel()
            if motion_id is not None:
                stops.append(("cancel", motion_id))

        def open_():
            start.wait()
            if run.opened(3):
                stops.append(("open", 3))

        threads = [threading.Thread(target=cancel), threading.Thread(target=open_)]
        for t in threads:
            t.start()
        for t in threads:
            t.join()
        assert len(stops) == 1 and stops[0][1] == 3


class FakeNode:
    """What MoveRunner asks of its node: a publisher, subscriber counts (planner and controller present)."""

    def __init__(self):
        self.published = []

    def create_publisher(self, msg_type, topic, qos):
        return SimpleNamespace(publish=self.published.append)

    def count_subscribers(self, topic):
        return 1

    def get_namespace(self):
        return "/dexter"


class FakeCore:
    """The servo core's measurement (its stamp set by the test) and the stops asked of it."""

    def __init__(self):
        self.stamp_ns = 1_000_000_000
        self.stats = SimpleNamespace(watchdog_trips=0)
        self.stops = []

    def measurement(self):
        return SimpleNamespace(position=MODEL.home.copy(), stamp_ns=self.stamp_ns)

    def stop(self, ends=0):
        self.stops.append(ends)

    def hold(self, ends=0):
        pass


@pytest.fixture
def runner():
    return MoveRunner(FakeNode(), FakeCore(), MotionBook(), 5.0, 0, DropCounter())


def joint_request():
    request, reason = joint_goal(MODEL, MODEL.to_user(MODEL.home) + 10.0, 0.5)
    assert reason == ""
    return request


def finish(coroutine):
    """Run a coroutine that does not wait (any more); returns its value."""
    with pytest.raises(StopIteration) as stop:
        coroutine.send(None)
    return stop.value.value


def status(motion_id, state, stamp_ns, **fields):
    msg = MotionStatus(motion_id=motion_id, state=state, **fields)
    msg.stamp.sec, msg.stamp.nanosec = divmod(stamp_ns, 1_000_000_000)
    return msg


def test_a_motion_its_opener_stops_is_never_requested(runner):
    def on_open(motion_id):
        runner.stop("canceled before the motion started; nothing moved", motion_id=motion_id)

    outcome = finish(runner.run(joint_request(), 0.5, True, on_open=on_open))
    assert not outcome.success and outcome.error_code == ErrorCode.STOPPED_BY_REQUEST
    assert outcome.state == MotionState.STOPPED and "nothing moved" in outcome.message
    # Only the stop of that motion went out, never its request.
    assert [m.type for m in runner.node.published] == [MotionRequest.TYPE_STOP]
    assert not runner.book.busy()


def test_a_goal_hears_only_the_statuses_the_runner_accepted(runner):
    heard = []
    opened = []
    move = runner.run(joint_request(), 0.5, True, on_open=opened.append, on_status=heard.append)
    move.send(None)  # requested; waits for its acceptance
    motion_id = opened[0]
    request_ns = runner.core.stamp_ns
    runner.core.stamp_ns += 500_000_000
    runner.on_status(status(motion_id, MotionStatus.ACCEPTED, request_ns))
    move.send(None)  # accepted; waits for its end
    genuine = status(motion_id, MotionStatus.EXECUTING, request_ns + 100_000_000, max_tracking_error=0.001)
    runner.on_status(genuine)
    for spoof in (status(motion_id, MotionStatus.EXECUTING, runner.core.stamp_ns + 10**11),  # in the future
                  status(motion_id, MotionStatus.EXECUTING, request_ns - 1),  # before the request
                  status(motion_id, 42, request_ns + 100_000_000),  # no such state
                  status(motion_id + 1, MotionStatus.EXECUTING, request_ns + 100_000_000)):  # another motion
        runner.on_status(spoof)
    done = status(motion_id, MotionStatus.SUCCEEDED, runner.core.stamp_ns, message="goal reached")
    runner.on_status(done)
    outcome = finish(move)
    assert outcome.success and outcome.state == MotionState.SUCCEEDED
    assert [m.state for m in heard] == [MotionStatus.ACCEPTED, MotionStatus.EXECUTING, MotionStatus.SUCCEEDED]
    assert heard[1] is genuine and runner.drops.count(reason=None) == 4


def test_a_refused_move_opens_nothing_and_is_reported_without_a_state(runner):
    runner.book.open(MotionRequest.TYPE_JOINT, True, 1e9)
    opened = []
    outcome = finish(runner.run(joint_request(), 0.5, True, on_open=opened.append))
    assert outcome.error_code == ErrorCode.BUSY and outcome.state is None and opened == []


@pytest.mark.parametrize("outcome, canceled, code", [
    (Outcome(True, "goal reached", ErrorCode.SUCCESSFUL, 1, MotionState.SUCCEEDED), False, Result.SUCCESS),
    (Outcome(True, "goal reached", ErrorCode.SUCCESSFUL, 1, MotionState.SUCCEEDED), True, Result.SUCCESS),
    (Outcome(False, "c", ErrorCode.STOPPED_BY_REQUEST, 1, MotionState.STOPPED), True, Result.ERROR_CANCELED),
    (Outcome(False, "s", ErrorCode.STOPPED_BY_REQUEST, 1, MotionState.STOPPED), False, Result.ERROR_STOPPED),
    (Outcome(False, "busy", ErrorCode.BUSY), False, Result.ERROR_BUSY),
    (Outcome(False, "busy", ErrorCode.BUSY), True, Result.ERROR_BUSY),
    (Outcome(False, "planner not running", ErrorCode.NODE_MISSING), False, Result.ERROR_NODE_MISSING),
    (Outcome(False, "no answer", ErrorCode.NO_RESPONSE, 1, MotionState.ABORTED), False, Result.ERROR_NODE_MISSING),
    (Outcome(False, "bad", ErrorCode.INVALID_GOAL), False, Result.ERROR_INVALID_GOAL),
    (Outcome(False, "unreachable", ErrorCode.PLANNING_FAILED, 1, MotionState.REJECTED), False,
     Result.ERROR_REJECTED),
    (Outcome(False, "tolerance", ErrorCode.PATH_TOLERANCE_VIOLATED, 1, MotionState.ABORTED), False,
     Result.ERROR_ABORTED),
    (Outcome(False, "newer", ErrorCode.PREEMPTED_BY_NEWER, 1, MotionState.PREEMPTED), False,
     Result.ERROR_PREEMPTED),
])
def test_each_end_of_a_motion_has_its_move_arm_error_code(outcome, canceled, code):
    assert result_code(outcome, canceled) == code


def test_cancel_run_stops_only_the_goal_whose_motion_has_an_id():
    from dexter_driver.motions.goal_run import GoalRun, cancel_run

    stopped = []

    def stop(message, motion_id):
        stopped.append((message, motion_id))

    running, waiting = GoalRun(), GoalRun()
    running.opened(7)
    runs = {b"a": running, b"b": waiting}
    cancel_run(runs, b"a", stop, "canceled")
    cancel_run(runs, b"b", stop, "canceled")  # no id yet: its opener stops it
    cancel_run(runs, b"gone", stop, "canceled")
    assert stopped == [("canceled", 7)]
    assert running.cancel_requested and waiting.cancel_requested and waiting.opened(8)
