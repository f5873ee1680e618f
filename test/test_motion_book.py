"""The driver's motion book: one motion at a time, refusal with busy, and the preemption of followed trajectories."""

from dexter_driver.motions.motion import MotionBook
from dexter_interfaces.msg import MotionRequest, MotionStatus
from dexter_model.motion_state import ErrorCode, MotionState

TRAJECTORY = MotionRequest.TYPE_TRAJECTORY
JOINT = MotionRequest.TYPE_JOINT


def status(motion_id, state, error_code=0):
    return MotionStatus(motion_id=motion_id, state=state, error_code=error_code)


def test_a_trajectory_replaces_a_running_trajectory_which_ends_preempted():
    book = MotionBook()
    first, reason = book.open_replacing(TRAJECTORY, True, 1e9, 0, "preempted by a newer goal")
    assert reason == ""
    book.update(status(first.motion_id, MotionStatus.EXECUTING))
    second, reason = book.open_replacing(TRAJECTORY, True, 1e9, 0, "preempted by a newer goal")
    assert reason == "" and second.preempts == (first.motion_id,)
    assert first.finished.done() and first.state == MotionState.PREEMPTED
    assert first.error_code == ErrorCode.PREEMPTED_BY_NEWER and first.message == "preempted by a newer goal"
    # Until the new motion is accepted, the arm keeps following the commands of the one it replaced.
    assert book.follows(first.motion_id) and book.follows(second.motion_id) and not book.follows(0)
    book.accept(second.motion_id, "first command")
    assert not book.follows(first.motion_id) and book.follows(second.motion_id)
    # The late PREEMPTED status of the controller changes nothing.
    assert book.update(status(first.motion_id, MotionStatus.PREEMPTED, MotionStatus.PREEMPTED_BY_NEWER)) is None
    assert book.active_id() == second.motion_id


def test_a_pending_replacement_carries_on_what_its_predecessor_replaced():
    book = MotionBook()
    a, _ = book.open_replacing(TRAJECTORY, True, 1e9, 0, "p")
    book.update(status(a.motion_id, MotionStatus.EXECUTING))
    b, _ = book.open_replacing(TRAJECTORY, True, 1e9, 0, "p")
    c, _ = book.open_replacing(TRAJECTORY, True, 1e9, 0, "p")  # b never got accepted
    assert c.preempts == (b.motion_id, a.motion_id)
    assert book.follows(a.motion_id) and book.follows(b.motion_id)


def test_a_trajectory_is_refused_busy_while_a_dexter_move_runs_and_the_reverse():
    book = MotionBook()
    move = book.open(JOINT, True, 1e9)
    record, reason = book.open_replacing(TRAJECTORY, True, 1e9, 0, "p")
    assert record is None and reason.startswith(f"busy: motion {move.motion_id}")
    assert not move.finished.done() and book.active_id() == move.motion_id
    book.stop("stopped")
    trajectory, _ = book.open_replacing(TRAJECTORY, True, 1e9, 0, "p")
    assert book.busy_reason().startswith(f"busy: motion {trajectory.motion_id}")


def test_stop_of_one_motion_leaves_another_alone():
    book = MotionBook()
    record, _ = book.open_replacing(TRAJECTORY, True, 1e9, 0, "p")
    assert book.stop("canceled", motion_id=record.motion_id + 1) is None and not record.finished.done()
    assert book.stop("canceled", motion_id=record.motion_id) == record.motion_id
    assert record.state == MotionState.STOPPED and record.error_code == ErrorCode.STOPPED_BY_REQUEST
    assert book.follows(0)
