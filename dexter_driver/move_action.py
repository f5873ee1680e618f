"""The ``move_arm`` action (dexter_interfaces/action/MoveArm): Dexter moves with feedback and cancel.

A goal is served by the driver's own move-service path: it becomes a
``MoveArmQ``/``MoveArmC``/``MoveArmC7`` request (``wait`` true) handed to the
same coroutine that serves the service, so validation, the one-motion policy,
the planner/controller hand-shake and completion are those of the services.
This module adds what a service cannot do:

- feedback at every ``motion_status`` report of the motion (progress, planned
  sim time left, tracking error) with the measured joints, pose and elbow;
- cancel: a controlled stop, as the ``stop`` service (each joint decelerates
  at its limit, then holds);
- a result with an error code (``MoveArm.Result.ERROR_*``) and the final
  errors against the goal.

The motion a goal started is recognised by the driver's
:class:`~dexter_driver.motion.MotionBook` telling it when a record is opened:
the service path opens it synchronously inside the awaited call.
"""

import math

import numpy as np
from rclpy.action import ActionServer, CancelResponse
from std_srvs.srv import Trigger

from dexter_common import topics
from dexter_interfaces.action import MoveArm
from dexter_interfaces.msg import MotionStatus
from dexter_interfaces.srv import MoveArmC, MoveArmC7, MoveArmQ
from dexter_model.motion_state import ErrorCode, MotionState
from dexter_model.pose import pose_to_transform, rotation_error, wrap_angle

from .validation import check_cartesian_goal, check_joint_goal

Goal, Result = MoveArm.Goal, MoveArm.Result

#: Error code of each terminal motion state (MotionStatus) a goal can end in.
_STATE_CODES = {
    MotionState.SUCCEEDED: Result.SUCCESS,
    MotionState.REJECTED: Result.ERROR_REJECTED,
    MotionState.ABORTED: Result.ERROR_ABORTED,
    MotionState.STOPPED: Result.ERROR_STOPPED,
    MotionState.PREEMPTED: Result.ERROR_PREEMPTED,
}
_MODES = {Goal.MODE_Q: "q", Goal.MODE_C: "c", Goal.MODE_C7: "c7"}


def goal_problem(model, goal):
    """Reason to refuse a MoveArm goal before anything moves, or "" (the move services' own checks)."""
    if goal.mode not in _MODES:
        return f"mode {goal.mode} unknown: use {Goal.MODE_Q} (q), {Goal.MODE_C} (c) or {Goal.MODE_C7} (c7)"
    target = list(goal.target)
    if goal.mode == Goal.MODE_Q:
        return check_joint_goal(model, target, goal.velocity)
    j0 = goal.j0 if goal.mode == Goal.MODE_C7 else None
    return check_cartesian_goal(model, target, goal.elbow, goal.velocity, j0=j0)


def service_request(goal):
    """The move-service request (``wait`` true) equivalent to a valid goal, and an empty response."""
    if goal.mode == Goal.MODE_Q:
        return MoveArmQ.Request(q=list(goal.target), velocity=goal.velocity, wait=True), MoveArmQ.Response()
    if goal.mode == Goal.MODE_C:
        request = MoveArmC.Request(p=list(goal.target), elbow=goal.elbow, velocity=goal.velocity, wait=True)
        return request, MoveArmC.Response()
    request = MoveArmC7.Request(p=list(goal.target), elbow=goal.elbow, j0=goal.j0, velocity=goal.velocity, wait=True)
    return request, MoveArmC7.Response()


def goal_errors(model, goal, q):
    """Errors of the measured joints ``q`` (rad) against a valid goal.

    Returns
    -------
    tuple
        (joint_error deg list, empty unless MODE_Q; position error mm; orientation error deg; elbow error deg).
    """
    if goal.mode == Goal.MODE_Q:
        q_goal = model.from_user(list(goal.target))
        T_goal = model.fk(q_goal)
        elbow_goal = model.elbow_angle(q_goal)
        joint_error = (np.asarray(goal.target) - model.to_user(q)).tolist()
    else:
        T_goal = pose_to_transform(list(goal.target))
        elbow_goal = math.radians(goal.elbow)
        joint_error = []
    T = model.fk(q)
    position_mm = 1000.0 * float(np.linalg.norm(T_goal[:3, 3] - T[:3, 3]))
    orientation_deg = math.degrees(float(np.linalg.norm(rotation_error(T_goal[:3, :3], T[:3, :3]))))
    elbow_deg = math.degrees(float(wrap_angle(elbow_goal - model.elbow_angle(q))))
    return joint_error, position_mm, orientation_deg, elbow_deg


class _Running:
    """The goal being served and the motion it opened."""

    def __init__(self, handle):
        self.handle = handle
        self.record = None
        self.last_status = None


class MoveArmServer:
    """Action server ``move_arm`` on the driver node.

    Parameters
    ----------
    node : rclpy.node.Node
        The driver node (namespace ``/dexter``).
    model : dexter_model.RobotModel
        The driver's robot model (units, limits, FK).
    book : dexter_driver.motion.MotionBook
        The driver's motion book (tells which motion a goal opened).
    moves : dict
        ``"q"``, ``"c"``, ``"c7"`` -> the coroutine serving ``move_arm_q``/``_c``/``_c7``
        (``request, response -> response``).
    stop : callable
        The ``stop`` service callback (``request, response -> response``).
    measurement : callable
        Returns the latest encoder measurement (``.position`` in rad).
    callback_group : rclpy.callback_groups.CallbackGroup
        A reentrant group shared with the services (the goal awaits the motion's end).
    """

    def __init__(self, node, model, book, moves, stop, measurement, callback_group, name="move_arm"):
        self._node = node
        self._model = model
        self._moves = {mode: moves[key] for mode, key in _MODES.items()}
        self._book = book
        self._stop = stop
        self._measurement = measurement
        self._running = None
        book.on_open(self._on_open)
        node.create_subscription(MotionStatus, topics.MOTION_STATUS, self._on_status, topics.STATUS,
                                 callback_group=callback_group)
        self._server = ActionServer(node, MoveArm, name, execute_callback=self._execute,
                                    cancel_callback=self._cancel, callback_group=callback_group,
                                    feedback_pub_qos_profile=topics.STATUS)

    def destroy(self):
        """Destroy the action server."""
        self._server.destroy()

    # --- callbacks ---------------------------------------------------------------

    def _on_open(self, record):
        if self._running is not None and self._running.record is None:
            self._running.record = record

    def _on_status(self, msg):
        running = self._running
        if running is None or running.record is None or msg.motion_id != running.record.motion_id:
            return
        running.last_status = msg
        if msg.state != MotionState.EXECUTING:
            return
        q = self._measurement().position
        feedback = MoveArm.Feedback(progress=float(msg.progress), time_remaining=float(msg.time_remaining),
                                    max_tracking_error=math.degrees(msg.max_tracking_error))
        feedback.stamp = msg.stamp
        feedback.q = self._model.to_user(q).tolist()
        feedback.p = self._model.pose(q).tolist()
        feedback.elbow = math.degrees(float(self._model.elbow_angle(q)))
        if len(msg.tracking_error) == self._model.n:
            feedback.tracking_error = np.degrees(msg.tracking_error).tolist()
        running.handle.publish_feedback(feedback)

    def _cancel(self, handle):
        # Cancel = the stop service, but only for the motion this goal runs (a goal that has not
        # opened its motion yet ends as canceled before it does).
        running = self._running
        if running is not None and running.handle is handle and running.record is not None:
            self._stop(Trigger.Request(), Trigger.Response())
        return CancelResponse.ACCEPT

    async def _execute(self, handle):
        goal = handle.request
        problem = goal_problem(self._model, goal)
        if problem:
            return self._end(handle, goal, Result.ERROR_INVALID_GOAL, problem, valid=False)
        if handle.is_cancel_requested:
            return self._end(handle, goal, Result.ERROR_CANCELED, "canceled before the motion started; nothing moved")
        request, response = service_request(goal)
        running = self._running = _Running(handle)
        try:
            response = await self._moves[goal.mode](request, response)
        finally:
            self._running = None
        record = running.record
        if record is None:
            # Refused before a motion was opened (the goal itself was valid): either another motion
            # runs (still, as the refusal did not wait), or the planner or controller is missing.
            code = Result.ERROR_BUSY if self._book.busy() else Result.ERROR_NODE_MISSING
        elif handle.is_cancel_requested and record.state == MotionState.STOPPED:
            code = Result.ERROR_CANCELED
        elif record.error_code == ErrorCode.NO_RESPONSE:
            code = Result.ERROR_NODE_MISSING  # the planner and controller never answered the request
        else:
            code = _STATE_CODES.get(record.state, Result.ERROR_ABORTED)
        message = response.message
        if code == Result.ERROR_CANCELED:
            message = "canceled: controlled stop, arm holding"
        return self._end(handle, goal, code, message, status=running.last_status)

    # --- result ------------------------------------------------------------------

    def _end(self, handle, goal, code, message, valid=True, status=None):
        q = self._measurement().position
        result = Result(success=code == Result.SUCCESS, error_code=code, message=message,
                        q=self._model.to_user(q).tolist())
        if valid:
            result.joint_error, result.position_error, result.orientation_error, result.elbow_error = \
                goal_errors(self._model, goal, q)
        else:
            result.position_error = result.orientation_error = result.elbow_error = math.nan
        result.max_tracking_error = math.degrees(status.max_tracking_error) if status is not None else 0.0
        if code == Result.SUCCESS:
            handle.succeed()
        elif code == Result.ERROR_CANCELED and handle.is_cancel_requested:
            handle.canceled()
        else:
            handle.abort()
        return result

