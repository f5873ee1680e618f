"""The motion lifecycle: one record of how each motion ended, which the servo core, the command gate and the
lockstep rule all ask (no ROS)."""

import numpy as np
import pytest
from builtin_interfaces.msg import Time

from dexter_common.drops import DropCounter, DropReason
from dexter_driver.servo.command_gate import CommandGate
from dexter_driver.hardware.core import DriverCore
from dexter_driver.hardware.lifecycle import MotionLifecycle, Refusal, RefusalKind
from dexter_driver.servo.lockstep import LockstepRule
from dexter_driver.motions.motion import MotionBook
from dexter_interfaces.msg import JointCommand, MotionRequest, MotionStatus
from dexter_model import RobotModel
from dexter_model.motion_state import MotionState

MODEL = RobotModel.from_yaml("dexter")
N = MODEL.n
ENDS = [MotionState.SUCCEEDED, MotionState.ABORTED, MotionState.STOPPED, MotionState.PREEMPTED,
        MotionState.REJECTED]


def trip(lifecycle, motion_id):
    with lifecycle.lock:
        lifecycle.trip_locked(motion_id)


def end_by_driver(lifecycle, motion_id):
    with lifecycle.lock:
        lifecycle.end_locked(motion_id)


def refusal(lifecycle, motion_id, kind="command"):
    with lifecycle.lock:
        return lifecycle.refusal_locked(kind, motion_id)


@pytest.mark.parametrize("state", ENDS, ids=[s.label for s in ENDS])
def test_only_a_motion_that_succeeded_or_aborted_after_its_acceptance_owes_a_final_hold(state):
    lifecycle = MotionLifecycle()
    lifecycle.closed(4, state, accepted=True)
    planned = state in (MotionState.SUCCEEDED, MotionState.ABORTED)
    assert lifecycle.final_hold_due(4) is planned and lifecycle.final_hold_owed() is planned
    assert lifecycle.ended_as_planned(4) is planned
    assert not lifecycle.final_hold_due(3), "only the motion closed last"
    lifecycle.closed(5, state, accepted=False)
    assert not lifecycle.final_hold_due(5) and not lifecycle.final_hold_owed(), "never commanded: no hold is due"


def test_the_final_hold_is_applied_once_and_seen_once():
    lifecycle = MotionLifecycle()
    lifecycle.final_hold_applied(4)  # the hold may come before the final status
    lifecycle.closed(4, MotionState.SUCCEEDED, accepted=True)
    assert not lifecycle.final_hold_owed() and not lifecycle.final_hold_due(4)
    assert lifecycle.take_applied_final_hold() == 4
    assert lifecycle.take_applied_final_hold() == 0


def test_a_final_hold_given_up_on_is_not_waited_for_again():
    lifecycle = MotionLifecycle()
    lifecycle.closed(4, MotionState.ABORTED, accepted=True)
    lifecycle.give_up_final_hold()
    assert not lifecycle.final_hold_owed() and lifecycle.take_applied_final_hold() == 0


def test_a_motion_the_driver_ended_is_refused_and_owes_no_final_hold():
    lifecycle = MotionLifecycle()
    end_by_driver(lifecycle, 4)
    lifecycle.closed(4, MotionState.ABORTED, accepted=True)  # e.g. ended by the driver's hold, then closed
    assert refusal(lifecycle, 4, "hold") == Refusal(RefusalKind.ENDED, "hold of motion 4 after the motion was ended")
    assert not lifecycle.final_hold_due(4)
    end_by_driver(lifecycle, 0)  # a stop that ends no motion leaves the record as it is
    assert refusal(lifecycle, 4).old_motion and refusal(lifecycle, 5) is None and refusal(lifecycle, 0) is None


def test_a_tripped_motion_stays_stale_whatever_the_book_then_closes_it_as():
    # The freeze scenario: a controller frozen (SIGSTOP) past the watchdog. The core books the trip; later the
    # book closes the motion ABORTED (commands lost) and the resumed controller (SIGCONT) sends what it had
    # queued, its final hold among them. The book's close must not make that hold due: the arm braked to a stop
    # since and must stay there. The gate's final hold, the lockstep rule and the core all ask this one record.
    lifecycle = MotionLifecycle()
    book = MotionBook(lifecycle)
    rule = LockstepRule(book, lifecycle)
    record = book.open(MotionRequest.TYPE_JOINT, True, 1e9)
    book.accept(record.motion_id, "first command")
    trip(lifecycle, record.motion_id)
    assert lifecycle.commands_lost(record.motion_id) and rule.commands_lost()
    book.expire(0.0, watchdog_trips=1, response_timeout=2.0)
    assert lifecycle.last_closed().state == MotionState.ABORTED and lifecycle.last_closed().accepted
    assert not lifecycle.final_hold_due(record.motion_id) and not rule.commanded() and not rule.owed(1)
    stale = refusal(lifecycle, record.motion_id, "hold")
    assert stale.kind is RefusalKind.TRIPPED and stale.text.endswith("after its watchdog tripped (stale)")


def test_a_trip_concerns_its_own_motion_only():
    lifecycle = MotionLifecycle()
    trip(lifecycle, 4)
    assert not lifecycle.commands_lost(5) and not lifecycle.commands_lost(0) and refusal(lifecycle, 5) is None
    lifecycle.closed(5, MotionState.SUCCEEDED, accepted=True)
    assert lifecycle.final_hold_due(5)


@pytest.fixture
def servo():
    core = DriverCore(MODEL)
    book = MotionBook(core.lifecycle)
    gate = CommandGate(core, book, 0, DropCounter(), max_jump=np.radians(5.0))
    yield core, book, gate
    core.close()


def command(motion_id, stamp_ns, q, mode=JointCommand.MODE_TRACK, samples=10):
    return JointCommand(stamp=Time(sec=0, nanosec=stamp_ns), motion_id=motion_id, mode=mode,
                        sample_times=[0.004 * k for k in range(samples)], position=np.tile(q, samples).tolist(),
                        velocity=[0.0] * (samples * N), effort=[0.0] * (samples * N))


def test_a_motion_booked_as_ended_neither_brakes_nor_trips_on_its_last_command(servo):
    core, book, gate = servo
    record = book.open(MotionRequest.TYPE_JOINT, True, 1e9)
    q = core.measurement().position
    gate.latest_state_ns = 0
    assert gate.apply(command(record.motion_id, 0, q))  # its first command: the motion is accepted
    core.step()
    book.stop("ended", record.motion_id)  # a stop in the book alone: its last command still runs out
    assert core.lifecycle.last_closed().state == MotionState.STOPPED
    assert not core.lifecycle.ended_as_planned(record.motion_id)
    for _ in range(100):  # past the 36 ms horizon and the 20 ms timeout
        core.step()
    assert core.braking and core.watchdog_tripped, "a motion not ended as planned is watched to the end"

    following = book.open(MotionRequest.TYPE_JOINT, True, 1e9)
    gate.latest_state_ns = core.stamp_ns()
    assert gate.apply(command(following.motion_id, gate.latest_state_ns, core.measurement().position))
    core.step()
    book.update(MotionStatus(motion_id=following.motion_id, state=MotionStatus.SUCCEEDED))
    assert core.lifecycle.ended_as_planned(following.motion_id)
    for _ in range(100):
        core.step()
    assert not core.braking and not core.watchdog_tripped and core.stats.watchdog_trips == 1


def test_a_stale_final_hold_after_a_trip_is_dropped_as_the_old_motions(servo):
    core, book, gate = servo
    record = book.open(MotionRequest.TYPE_JOINT, True, 1e9)
    gate.latest_state_ns = 0
    assert gate.apply(command(record.motion_id, 0, core.measurement().position))
    for _ in range(100):
        core.step()
    assert core.lifecycle.commands_lost(record.motion_id)
    book.expire(0.0, core.statistics().watchdog_trips, response_timeout=2.0)
    gate.latest_state_ns = core.stamp_ns()
    held = core.measurement().position
    assert not gate.apply(command(record.motion_id, gate.latest_state_ns, held, mode=JointCommand.MODE_HOLD, samples=1))
    assert gate.drops.count(reason=DropReason.OLD_MOTION) == 1 and gate.last_stamp_ns == 0
    assert core.lifecycle.take_applied_final_hold() == 0


def test_a_command_taken_after_its_motion_ended_as_planned_is_not_watched():
    # The gate checked the command against the book just before the final status closed the motion: it reaches
    # the core after the end. No brake, no watchdog for it; the same commands of a running motion are watched.
    for motion_id, watched in ((7, False), (8, True)):
        core = DriverCore(MODEL)
        try:
            q = core.measurement().position
            offsets = 0.004 * np.arange(10)

            def send():
                assert core.command(core.time, offsets, np.tile(q, 10), np.zeros(10 * N), np.zeros(10 * N),
                                    motion_id) is None
                for _ in range(4):
                    core.step()

            send()
            core.lifecycle.closed(7, MotionState.SUCCEEDED, accepted=True)
            core.step()  # the end is seen while the first command runs
            send()  # then the late command is taken
            for _ in range(100):  # past the 36 ms horizon and the 20 ms timeout
                core.step()
            assert core.braking is watched and core.watchdog_tripped is watched
        finally:
            core.close()
