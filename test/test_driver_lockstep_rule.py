"""Fast mode's lockstep rule: the states at which the servo loop waits for the controller's command."""

import pytest
from builtin_interfaces.msg import Time

from dexter_driver.hardware.lifecycle import MotionLifecycle
from dexter_driver.servo.lockstep import LockstepRule
from dexter_driver.motions.motion import MotionBook
from dexter_interfaces.msg import MotionRequest, MotionStatus

REQUEST_NS = 40_000_000


@pytest.fixture
def parts():
    lifecycle = MotionLifecycle()
    book = MotionBook(lifecycle)
    return LockstepRule(book, lifecycle), book, lifecycle


def trip(lifecycle, motion_id):
    """The servo core's watchdog trips on ``motion_id`` (as the core books it, under the lock)."""
    with lifecycle.lock:
        lifecycle.trip_locked(motion_id)


def start(book, state=MotionStatus.EXECUTING):
    record = book.open(MotionRequest.TYPE_JOINT, True, 1e9)
    record.request = MotionRequest(motion_id=record.motion_id, stamp=Time(sec=0, nanosec=REQUEST_NS))
    book.update(MotionStatus(motion_id=record.motion_id, state=state))
    return record.motion_id


def end(book, motion_id, state):
    book.update(MotionStatus(motion_id=motion_id, state=state))


def test_no_motion_owes_nothing(parts):
    rule, *_ = parts
    assert not rule.owed(REQUEST_NS + 4_000_000)


def test_every_state_after_the_request_of_a_running_motion_is_owed_a_command(parts):
    rule, book, *_ = parts
    start(book)
    assert not rule.owed(REQUEST_NS), "the request's own state: the controller starts at the next one"
    assert rule.owed(REQUEST_NS + 4_000_000)


def test_a_trip_of_an_earlier_motion_does_not_release_the_next_one(parts):
    # A motion whose watchdog tripped after it had ended (a stop raced its last command) left the core
    # tripped on it; the next motion's states are still owed their commands, or the loop would run ahead
    # of the controller and trip the watchdog on a motion whose controller is alive.
    rule, book, lifecycle = parts
    first = start(book)
    book.stop("stopped by the stop service")
    trip(lifecycle, first)
    start(book)
    assert rule.owed(REQUEST_NS + 4_000_000)


def test_the_running_motions_trip_ends_the_wait(parts):
    rule, book, lifecycle = parts
    trip(lifecycle, start(book))
    assert rule.commands_lost() and not rule.owed(REQUEST_NS + 4_000_000)


@pytest.mark.parametrize("state, owed", [(MotionStatus.SUCCEEDED, True), (MotionStatus.ABORTED, True),
                                         (MotionStatus.STOPPED, False), (MotionStatus.PREEMPTED, False)])
def test_the_final_hold_is_owed_after_a_motion_ends_succeeded_or_aborted(parts, state, owed):
    rule, book, lifecycle = parts
    motion = start(book)
    end(book, motion, state)
    assert rule.owed(REQUEST_NS + 4_000_000) is owed
    lifecycle.final_hold_applied(motion)
    assert not rule.owed(REQUEST_NS + 4_000_000), "applied: nothing more is owed"


def test_an_aborted_motion_whose_commands_were_lost_owes_no_final_hold_then_or_at_the_next_start(parts):
    rule, book, lifecycle = parts
    motion = start(book)
    trip(lifecycle, motion)
    end(book, motion, MotionStatus.ABORTED)
    assert not rule.owed(REQUEST_NS + 4_000_000)
    start(book)  # a restarted controller's motion: nothing is owed at its request's own state
    assert not rule.owed(REQUEST_NS) and rule.owed(REQUEST_NS + 4_000_000)


def test_the_final_hold_of_the_motion_before_is_awaited_even_at_the_next_requests_state(parts):
    rule, book, lifecycle = parts
    motion = start(book)
    end(book, motion, MotionStatus.SUCCEEDED)
    start(book)
    assert rule.owed(REQUEST_NS)
    lifecycle.final_hold_applied(motion)
    assert not rule.owed(REQUEST_NS)


def test_a_motion_that_no_controller_accepted_owes_no_final_hold(parts):
    rule, book, lifecycle = parts
    record = book.open(MotionRequest.TYPE_JOINT, True, deadline=0.0)
    book.expire(1.0, watchdog_trips=0, response_timeout=2.0)  # no answer within the budget: ABORTED
    closed = lifecycle.last_closed()
    assert (closed.motion_id, closed.state, closed.accepted) == (record.motion_id, MotionStatus.ABORTED, False)
    assert not rule.owed(REQUEST_NS + 4_000_000)
