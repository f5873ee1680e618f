"""Running one Dexter move: checks, the motion request to the planner, its acceptance and its end.

Shared by the move services (and any other front end of the driver): each
builds a :class:`~dexter_interfaces.msg.MotionRequest` from its request with
the ``*_goal`` functions, then awaits :meth:`MoveRunner.run`. Policy (README):
one motion at a time, a move while another is pending or running is refused
with "busy"; ``stop`` ends the running motion with a controlled stop. A
front end that preempts (the FollowJointTrajectory server) passes
``replaces=True``: its motion replaces a running one of the same type.
"""

import time
from dataclasses import dataclass

import numpy as np

from dexter_common import topics
from dexter_common.conversions import ns_to_stamp, stamp_to_ns, transform_to_pose_msg
from dexter_common.drops import DropReason
from dexter_interfaces.msg import MotionRequest
from dexter_model.motion_state import ErrorCode, MotionState
from dexter_model.pose import pose_to_transform

from .validation import check_cartesian_goal, check_joint_goal

#: Wall seconds between publications of a request that no one has answered yet.
RESEND_INTERVAL_S = 0.4


@dataclass(frozen=True)
class Outcome:
    """How a move ended (or was answered, for ``wait: false``)."""

    success: bool
    message: str
    error_code: ErrorCode
    motion_id: int = 0
    #: The motion's state when the outcome was given (its end with ``wait``); None: refused before it opened.
    state: MotionState = None


def joint_goal(model, q_deg, velocity):
    """``(MotionRequest, reason)`` of a ``move_arm_q`` goal in degrees; reason "" when acceptable."""
    reason = check_joint_goal(model, q_deg, velocity)
    goal = MotionRequest(type=MotionRequest.TYPE_JOINT)
    if not reason:
        goal.goal_position = model.from_user(q_deg).tolist()
    return goal, reason


def cartesian_goal(model, p, elbow_deg, velocity, j0_deg=None):
    """``(MotionRequest, reason)`` of a ``move_arm_c`` (``j0_deg`` None) or ``move_arm_c7`` goal (mm, deg)."""
    reason = check_cartesian_goal(model, p, elbow_deg, velocity, j0=j0_deg)
    goal = MotionRequest(type=MotionRequest.TYPE_CARTESIAN if j0_deg is None else MotionRequest.TYPE_CARTESIAN_J0)
    if not reason:
        transform_to_pose_msg(pose_to_transform(p), goal.goal_pose)
        goal.goal_elbow = float(np.radians(elbow_deg))
        if j0_deg is not None:
            goal.goal_j0 = float(np.radians(j0_deg))
    return goal, reason


class MoveRunner:
    """The driver's side of a motion: request, acceptance, completion, stop, deadlines.

    Parameters
    ----------
    node : rclpy.node.Node
        The driver node (publisher of ``motion_request``, subscriber counts).
    core : dexter_driver.hardware.core.DriverCore
        The servo core (measurement, hold, stop).
    book : dexter_driver.motions.motion.MotionBook
        The one motion.
    response_timeout : float
        Wall s for planner and controller to accept a move.
    epoch_ns : int
        Offset of the stamps (0 in fast mode), ns.
    drops : dexter_common.drops.DropCounter
        Where dropped ``motion_status`` messages are counted.
    """

    def __init__(self, node, core, book, response_timeout, epoch_ns, drops):
        self.node, self.core, self.book, self.drops = node, core, book, drops
        self.response_timeout = float(response_timeout)
        self.epoch_ns = int(epoch_ns)
        self.request_pub = node.create_publisher(MotionRequest, topics.MOTION_REQUEST, topics.RELIABLE)
        #: motion id -> callable(MotionStatus) of the front end that waits for that motion.
        self._listeners = {}
        #: True while the simulation is paused (simulation control): a pending motion's answer waits for steps.
        self.paused = lambda: False

    def missing_node(self):
        """Why no motion can run now (planner or controller absent), or ""."""
        ns = self.node.get_namespace()
        if self.node.count_subscribers(topics.MOTION_REQUEST) == 0:
            return f"planner not running: nobody subscribes to {ns}/{topics.MOTION_REQUEST}"
        if self.node.count_subscribers(topics.PLANNED_TRAJECTORY) == 0:
            return f"controller not running: nobody subscribes to {ns}/{topics.PLANNED_TRAJECTORY}"
        return ""

    async def run(self, goal, velocity, wait, reason="", replaces=False, on_open=None, on_status=None):
        """Run the move ``goal`` (refused with ``reason`` when not empty); returns its :class:`Outcome`.

        With ``wait`` the outcome is the motion's end; without, its acceptance. ``replaces``: a running
        motion of the same type is preempted instead of refusing with busy. ``on_open(motion_id)`` is called
        when the motion gets its id, before it is requested: if it stops the motion there (a cancel that came
        first), nothing is requested. ``on_status(msg)`` is called with every motion_status of the motion
        that :meth:`on_status` accepts, until it ends.
        """
        if reason:
            return Outcome(False, reason, ErrorCode.INVALID_GOAL)
        missing = self.missing_node()
        if missing:
            return Outcome(False, missing, ErrorCode.NODE_MISSING)
        deadline = time.monotonic() + self.response_timeout
        # The request starts at the state before the motion opens: once it is open the servo loop steps on
        # (a paused one resumes), and a reading taken after would depend on how far it got.
        m = self.core.measurement()
        if replaces:
            record, busy = self.book.open_replacing(goal.type, wait, deadline, self.core.stats.watchdog_trips,
                                                    "preempted by a newer goal")
        else:
            busy = self.book.busy_reason()
            record = None if busy else self.book.open(goal.type, wait, deadline, self.core.stats.watchdog_trips)
        if busy:
            return Outcome(False, busy, ErrorCode.BUSY)
        goal.velocity = float(velocity)
        goal.start_position = m.position.tolist()
        goal.motion_id = record.motion_id
        if on_open is not None:
            on_open(record.motion_id)
            if record.finished.done():  # stopped by on_open: never requested
                self._stop_replaced(record)
                return self._ended(record)
        if on_status is not None:
            self._listeners[record.motion_id] = on_status
        try:
            ns_to_stamp(self.epoch_ns + m.stamp_ns, goal.stamp)
            record.request, record.sent_at = goal, time.monotonic()
            self.request_pub.publish(goal)
            await record.accepted
            if not record.accepted.result():
                self._stop_replaced(record)
                return self._ended(record)
            if wait:
                await record.finished
                return self._ended(record)
            return Outcome(True, f"motion {record.motion_id} accepted: {record.message}", ErrorCode.SUCCESSFUL,
                           record.motion_id, record.state)
        finally:
            self._listeners.pop(record.motion_id, None)

    @staticmethod
    def _ended(record):
        """The outcome of a motion that has ended."""
        return Outcome(record.state == MotionState.SUCCEEDED, record.message, record.error_code, record.motion_id,
                       record.state)

    def _stop_replaced(self, record):
        """A replacing motion that was not accepted: the controller still tracks the one it replaced, whose
        commands the driver no longer follows; stop that one in a controlled way instead of letting the watchdog
        catch it."""
        if not record.preempts:
            return
        self.core.stop(ends=record.preempts[0])
        for motion_id in record.preempts:
            self.request_pub.publish(self._stop_request(motion_id))

    def _plausible(self, msg):
        """Reason to drop a ``motion_status`` message (a :class:`DropReason`, detail), or None.

        A genuine status belongs to the running motion and is stamped between its request and the
        newest measurement (planner and controller stamp with the request or with a joint state). One of
        the motion that ended last is dropped as ``OLD_MOTION``, one of any other as ``NOT_THE_RUNNING_MOTION``.
        """
        try:
            MotionState(msg.state)
            ErrorCode(msg.error_code)
        except ValueError:
            return DropReason.UNKNOWN_STATE, f"state {msg.state}, error code {msg.error_code}"
        current = self.book.current()
        if current is None or current[0] != msg.motion_id:
            # The controller's own status of a motion the driver has just ended (a stop) comes after the end.
            return self.book.not_followed_reason(msg.motion_id), f"motion {msg.motion_id}"
        stamp_ns = stamp_to_ns(msg.stamp)
        request = current[1]
        if request is not None and stamp_ns < stamp_to_ns(request.stamp):
            return DropReason.STALE_STAMP, "older than the motion's request"
        if stamp_ns > self._newest_stamp_ns():
            return DropReason.FUTURE_STAMP, "newer than the newest measurement"
        return None

    def on_status(self, msg):
        """A ``motion_status`` message: update the book (which books a motion's end in the motion lifecycle: one
        that succeeded or aborted is owed no more commands, its final hold aside); a preempted one makes the core
        hold."""
        dropped = self._plausible(msg)
        if dropped is not None:
            self.drops.drop(topics.MOTION_STATUS, *dropped)
            return
        listener = self._listeners.get(msg.motion_id)
        if listener is not None:
            listener(msg)
        record = self.book.update(msg)
        # A motion that succeeded or aborted: the controller's final command holds the arm (at the goal, or where
        # it is on an abort); should it be lost, the core brakes to a stop once commands are overdue.
        if record is not None and record.state == MotionState.PREEMPTED:
            self.core.hold()

    def stop(self, message="stopped by the stop service; arm holding", motion_id=None):
        """Controlled stop of the arm and end of the motion; returns the stopped motion's id or None.

        With ``motion_id``, only that motion is stopped (and the arm only stopped if it was running).
        """
        active = self.book.active_id()
        if motion_id is not None and active != motion_id:
            return None
        # The core first (the arm brakes at once); it refuses the motion's commands from then on, so that
        # one the servo loop checked against the book just before the book closes cannot take over again.
        self.core.stop(ends=active)
        stopped = self.book.stop(message, motion_id)
        if stopped is not None:
            self.request_pub.publish(self._stop_request(stopped))
        return stopped

    def _newest_stamp_ns(self):
        """ROS time (ns) of the newest measurement."""
        return self.epoch_ns + self.core.measurement().stamp_ns

    def _stop_request(self, motion_id):
        """The TYPE_STOP request of ``motion_id``, stamped with the newest measurement (the controller's
        STOPPED status carries that stamp: when the stop was asked, in sim time)."""
        request = MotionRequest(type=MotionRequest.TYPE_STOP, motion_id=motion_id)
        ns_to_stamp(self._newest_stamp_ns(), request.stamp)
        return request

    def check_deadlines(self):
        """Re-send an unanswered request; fail a motion whose planner/controller went silent (wall budget)."""
        now = time.monotonic()
        if self.paused():
            self.book.postpone(now + self.response_timeout)
        again = self.book.resend_due(now, RESEND_INTERVAL_S)
        if again is not None:
            self.request_pub.publish(again)
        # Lost commands: the core is already braking to a stop along the path; holding the measured
        # position instead would be an abrupt stop with a rebound.
        if self.book.expire(now, self.core.statistics().watchdog_trips, self.response_timeout) == ErrorCode.NO_RESPONSE:
            self.core.hold(ends=self.book.lifecycle.last_closed().motion_id)
