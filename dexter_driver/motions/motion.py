"""Book-keeping of the one motion the driver runs at a time.

Policy (documented in the README): a move request while another motion is
pending or running is refused with "busy"; ``stop`` ends the running motion.
A followed trajectory (FollowJointTrajectory goal) replaces a running motion
of its own type instead (:meth:`MotionBook.open_replacing`, the preemption
joint_trajectory_controller does): the replaced motion ends PREEMPTED at
once, and its commands are still followed until the new motion is accepted,
so that the arm keeps tracking while the new trajectory is planned.
A motion is *pending* from its request until the controller accepts it (or
the planner rejects it) and *active* until a terminal status arrives. A
pending request is published again every ``resend_interval``: a node that
was just (re)started may not have matched the first one. The planner and
controller treat a repeated motion id as the same motion.
"""

import threading
from dataclasses import dataclass, field

from rclpy.task import Future

from dexter_common.drops import DropReason
from dexter_model.motion_state import ErrorCode, MotionState

from ..hardware.lifecycle import MotionLifecycle

PENDING = MotionState.PENDING


@dataclass
class MotionRecord:
    """One motion as the driver sees it."""

    motion_id: int
    type: int
    wait: bool
    deadline: float
    watchdog_trips: int = 0
    request: object = None
    sent_at: float = 0.0
    state: MotionState = PENDING
    message: str = ""
    error_code: ErrorCode = ErrorCode.SUCCESSFUL
    progress: float = 0.0
    #: Ids of the motions this one replaced; their commands are followed while this one is pending.
    preempts: tuple = ()
    accepted: Future = field(default_factory=Future)
    finished: Future = field(default_factory=Future)


class MotionBook:
    """Thread-safe record of the pending or active motion.

    Parameters
    ----------
    lifecycle : dexter_driver.hardware.lifecycle.MotionLifecycle, optional
        Where each motion's end is booked, shared with the servo core (default: a record of the book's own).
    """

    def __init__(self, lifecycle=None):
        self._cv = threading.Condition()
        self._next_id = 1
        self._current = None
        self.lifecycle = MotionLifecycle() if lifecycle is None else lifecycle

    # --- loop-thread queries ----------------------------------------------

    def has_pending(self):
        """True while a request waits for the planner and controller."""
        with self._cv:
            return self._current is not None and self._current.state == PENDING

    def lockstep_active(self):
        """True while an accepted motion runs (the controller commands the driver)."""
        with self._cv:
            return self._current is not None and self._current.state != PENDING and not self._current.state.terminal

    def busy(self):
        """True while a motion is pending or running."""
        with self._cv:
            return self._current is not None

    def active_id(self):
        """Id of the pending or accepted motion, or 0.

        A command of a pending motion is followed too: the controller's first command and its
        ACCEPTED status travel on different topics and may arrive in either order.
        """
        with self._cv:
            return self._current.motion_id if self._current is not None else 0

    def not_followed_reason(self, motion_id):
        """Why a message of ``motion_id``, a motion that does not drive the arm, is dropped: ``OLD_MOTION`` for
        the motion that ended last (its sender's messages in flight at its end), ``NOT_THE_RUNNING_MOTION``
        for any other."""
        old = motion_id != 0 and motion_id == self.lifecycle.last_closed().motion_id
        return DropReason.OLD_MOTION if old else DropReason.NOT_THE_RUNNING_MOTION

    def current(self):
        """``(motion_id, request)`` of the pending or active motion, or None (request None until sent)."""
        with self._cv:
            record = self._current
            return None if record is None else (record.motion_id, record.request)

    def follows(self, motion_id):
        """True when a command of ``motion_id`` drives the arm: the current motion's (0 = a direct servo command,
        while no motion runs), or one it replaced while it is still pending."""
        with self._cv:
            record = self._current
            if record is None:
                return motion_id == 0
            return motion_id == record.motion_id or (record.state == PENDING and motion_id in record.preempts)

    def wait_for_change(self, timeout):
        """Block the calling (loop) thread until the book changes or ``timeout`` s pass."""
        with self._cv:
            self._cv.wait(timeout)

    def wake(self):
        """Wake every waiting thread (shutdown)."""
        with self._cv:
            self._cv.notify_all()

    # --- executor-thread updates --------------------------------------------

    def busy_reason(self):
        """Reason to refuse a new motion, or ""."""
        with self._cv:
            if self._current is None:
                return ""
            return (f"busy: motion {self._current.motion_id} is still running; "
                    "wait for it to end or call stop first (one motion at a time)")

    def open(self, motion_type, wait, deadline, watchdog_trips=0):
        """Start a pending motion; returns its record."""
        with self._cv:
            record = MotionRecord(self._next_id, motion_type, wait, deadline, watchdog_trips)
            self._next_id += 1
            self._current = record
            self._cv.notify_all()
        return record

    def open_replacing(self, motion_type, wait, deadline, watchdog_trips, message):
        """Start a pending motion that replaces a running one of the same type (which ends PREEMPTED).

        Returns
        -------
        tuple
            ``(record, "")``, or ``(None, reason)`` when a motion of another type runs (refused: busy).
        """
        with self._cv:
            old = self._current
            preempts = ()
            if old is not None:
                if old.type != motion_type:
                    return None, (f"busy: motion {old.motion_id} (a Dexter move) is still running; wait for it to "
                                  "end or call stop first")
                preempts = (old.motion_id,) + (old.preempts if old.state == PENDING else ())
                self._close(old, MotionState.PREEMPTED, message, ErrorCode.PREEMPTED_BY_NEWER)
            record = MotionRecord(self._next_id, motion_type, wait, deadline, watchdog_trips, preempts=preempts)
            self._next_id += 1
            self._current = record
            self._cv.notify_all()
            return record, ""

    def _accept(self, record, state, message):
        record.state = state
        record.message = message
        record.accepted.set_result(True)
        self._cv.notify_all()

    def _close(self, record, state, message, error_code):
        accepted = record.state != PENDING
        record.state = state
        record.message = message
        record.error_code = error_code
        if not record.accepted.done():
            record.accepted.set_result(False)
        if not record.finished.done():
            record.finished.set_result(state)
        if self._current is record:
            self._current = None
            self.lifecycle.closed(record.motion_id, state, accepted)
        self._cv.notify_all()

    def update(self, status):
        """Apply a motion_status message; returns the record it concerned, or None.

        A status with a state or error code this suite does not define is ignored (None).
        """
        try:
            state = MotionState(status.state)
            error_code = ErrorCode(status.error_code)
        except ValueError:
            return None
        if state == PENDING:
            return None
        with self._cv:
            record = self._current
            if record is None or status.motion_id != record.motion_id:
                return None
            record.progress = status.progress
            if state.terminal:
                self._close(record, state, status.message or state.label, error_code)
            elif record.state == PENDING:
                self._accept(record, state, status.message)
            else:
                record.state = state
            return record

    def accept(self, motion_id, message):
        """Mark the pending motion accepted without its ACCEPTED status (e.g. its first command arrived
        first, from a controller whose status publisher the driver has not matched yet)."""
        with self._cv:
            record = self._current
            if record is None or record.motion_id != motion_id or record.state != PENDING:
                return
            self._accept(record, MotionState.ACCEPTED, message)

    def stop(self, message, motion_id=None):
        """End the current motion (only if it is ``motion_id``, when given) as stopped; returns its id, or None."""
        with self._cv:
            record = self._current
            if record is None or (motion_id is not None and record.motion_id != motion_id):
                return None
            self._close(record, MotionState.STOPPED, message, ErrorCode.STOPPED_BY_REQUEST)
            return record.motion_id

    def postpone(self, deadline):
        """Give a pending motion's planner and controller until ``deadline`` (wall s) at least: the simulation
        is paused, and the controller checks a request only against a state at or after it."""
        with self._cv:
            record = self._current
            if record is not None and record.state == PENDING:
                record.deadline = max(record.deadline, deadline)

    def resend_due(self, now, interval):
        """The pending request to publish again (a node that joined late may have missed it), or None."""
        with self._cv:
            record = self._current
            if record is None or record.state != PENDING or record.request is None or now < record.sent_at + interval:
                return None
            record.sent_at = now
            return record.request

    def expire(self, now, watchdog_trips, response_timeout):
        """Fail a motion whose planner/controller went silent; returns the error code it ended with, or None."""
        with self._cv:
            record = self._current
            if record is None:
                return None
            if record.state == PENDING and now > record.deadline:
                self._close(record, MotionState.ABORTED,
                            f"no answer from the planner and controller within {response_timeout:.1f} s "
                            "(are dexter_planner and dexter_controller running?); the arm did not move",
                            ErrorCode.NO_RESPONSE)
                return ErrorCode.NO_RESPONSE
            if record.state != PENDING and watchdog_trips > record.watchdog_trips:
                self._close(record, MotionState.ABORTED,
                            "controller stopped sending joint_command during the motion: controlled stop at the "
                            "joints' acceleration limits along the path, then holding", ErrorCode.COMMANDS_LOST)
                return ErrorCode.COMMANDS_LOST
            return None
