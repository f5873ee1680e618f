"""The ``move_arm`` action (dexter_interfaces/action/MoveArm): Dexter moves with feedback and cancel.

A goal runs through the driver's :class:`~dexter_driver.motions.moves.MoveRunner`, the path of the move
services and of the FollowJointTrajectory server: it becomes the MotionRequest its move service would
send (:func:`motion_request`), so validation, the one-motion policy, the planner/controller hand-shake
and completion are those of the services. This module adds what a service cannot do:

- feedback at every ``motion_status`` report of the goal's motion that the runner accepted (progress,
  planned sim time left, tracking error) with the measured joints, pose and elbow;
- cancel: a controlled stop of this goal's motion, as the ``stop`` service (each joint decelerates at
  its limit, then holds);
- a result with an error code (``MoveArm.Result.ERROR_*``) and the final errors against the goal.

Each goal has its own :class:`~dexter_driver.motions.goal_run.GoalRun` (by goal id): a goal refused while
another runs leaves the running goal's feedback and cancel alone.
"""

import math

import numpy as np
from rclpy.action import ActionServer, CancelResponse

from dexter_common import topics
from dexter_interfaces.action import MoveArm
from dexter_model.motion_state import ErrorCode, MotionState
from dexter_model.pose import pose_to_transform, rotation_error, wrap_angle

from .goal_run import GoalRun, cancel_run
from .moves import cartesian_goal, joint_goal

Goal, Result = MoveArm.Goal, MoveArm.Result

#: Error code of each terminal motion state (MotionStatus) a goal can end in.
_STATE_CODES = {
    MotionState.SUCCEEDED: Result.SUCCESS,
    MotionState.REJECTED: Result.ERROR_REJECTED,
    MotionState.ABORTED: Result.ERROR_ABORTED,
    MotionState.STOPPED: Result.ERROR_STOPPED,
    MotionState.PREEMPTED: Result.ERROR_PREEMPTED,
}
#: Error code of a goal refused before its motion opened (the runner's reason).
_REFUSAL_CODES = {
    ErrorCode.INVALID_GOAL: Result.ERROR_INVALID_GOAL,
    ErrorCode.BUSY: Result.ERROR_BUSY,
    ErrorCode.NODE_MISSING: Result.ERROR_NODE_MISSING,
}
CANCELED_MESSAGE = "canceled: controlled stop, arm holding"
CANCELED_BEFORE_START = "canceled before the motion started; nothing moved"


def motion_request(model, goal):
    """``(MotionRequest, reason)`` of a goal: the request its move service would send; reason "" when valid."""
    target = list(goal.target)
    if goal.mode == Goal.MODE_Q:
        return joint_goal(model, target, goal.velocity)
    if goal.mode in (Goal.MODE_C, Goal.MODE_C7):
        j0 = goal.j0 if goal.mode == Goal.MODE_C7 else None
        return cartesian_goal(model, target, goal.elbow, goal.velocity, j0_deg=j0)
    return None, f"mode {goal.mode} unknown: use {Goal.MODE_Q} (q), {Goal.MODE_C} (c) or {Goal.MODE_C7} (c7)"


def result_code(outcome, canceled):
    """The ``MoveArm.Result`` error code of a goal whose motion ended with ``outcome``.

    Parameters
    ----------
    outcome : dexter_driver.motions.moves.Outcome
        How :meth:`~dexter_driver.motions.moves.MoveRunner.run` ended (``state`` None: refused before a motion opened).
    canceled : bool
        A cancel of this goal was accepted.
    """
    if outcome.success:
        return Result.SUCCESS
    if canceled and outcome.error_code == ErrorCode.STOPPED_BY_REQUEST:
        return Result.ERROR_CANCELED
    if outcome.error_code == ErrorCode.NO_RESPONSE:
        return Result.ERROR_NODE_MISSING  # the planner and controller never answered the request
    if outcome.state is None:
        return _REFUSAL_CODES.get(outcome.error_code, Result.ERROR_ABORTED)
    return _STATE_CODES.get(outcome.state, Result.ERROR_ABORTED)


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


class MoveArmServer:
    """Action server ``move_arm`` on the driver node.

    Parameters
    ----------
    node : rclpy.node.Node
        The driver node (namespace ``/dexter``).
    model : dexter_model.RobotModel
        The driver's robot model (units, limits, FK).
    core : dexter_driver.hardware.core.DriverCore
        The servo core (measured state).
    moves : dexter_driver.motions.moves.MoveRunner
        Runs each goal's motion, as it runs the move services'.
    callback_group : rclpy.callback_groups.CallbackGroup
        A reentrant group shared with the services (the goal awaits the motion's end).
    """

    def __init__(self, node, model, core, moves, callback_group, name=topics.MOVE_ARM):
        self._model, self._core, self._moves = model, core, moves
        #: goal uuid (bytes) -> its GoalRun, while the goal executes.
        self._runs = {}
        self._server = ActionServer(node, MoveArm, name, execute_callback=self._execute,
                                    cancel_callback=self._cancel, callback_group=callback_group,
                                    feedback_pub_qos_profile=topics.STATUS)

    def destroy(self):
        """Destroy the action server."""
        self._server.destroy()

    # --- callbacks ---------------------------------------------------------------

    def _feedback(self, msg):
        """The feedback of an EXECUTING status, with the measured state."""
        q = self._core.measurement().position
        feedback = MoveArm.Feedback(progress=float(msg.progress), time_remaining=float(msg.time_remaining),
                                    max_tracking_error=math.degrees(msg.max_tracking_error))
        feedback.stamp = msg.stamp
        feedback.q = self._model.to_user(q).tolist()
        feedback.p = self._model.pose(q).tolist()
        feedback.elbow = math.degrees(float(self._model.elbow_angle(q)))
        if len(msg.tracking_error) == self._model.n:
            feedback.tracking_error = np.degrees(msg.tracking_error).tolist()
        return feedback

    def _cancel(self, handle):
        # A goal not executing yet ends canceled when it starts; one whose motion has no id yet stops it
        # as soon as it gets one (GoalRun.opened).
        cancel_run(self._runs, bytes(handle.goal_id.uuid), self._moves.stop, CANCELED_MESSAGE)
        return CancelResponse.ACCEPT

    async def _execute(self, handle):
        goal = handle.request
        key = bytes(handle.goal_id.uuid)
        run = self._runs[key] = GoalRun()
        try:
            request, problem = motion_request(self._model, goal)
            if problem:
                return self._end(handle, goal, Result.ERROR_INVALID_GOAL, problem, valid=False)
            if handle.is_cancel_requested or run.cancel_requested:
                return self._end(handle, goal, Result.ERROR_CANCELED, CANCELED_BEFORE_START)

            def on_open(motion_id):
                if run.opened(motion_id):  # canceled in between: stopped before it is requested
                    self._moves.stop(CANCELED_BEFORE_START, motion_id=motion_id)

            def on_status(msg):
                run.last_status = msg
                if msg.state == MotionState.EXECUTING:
                    handle.publish_feedback(self._feedback(msg))

            outcome = await self._moves.run(request, goal.velocity, True, on_open=on_open, on_status=on_status)
        finally:
            self._runs.pop(key, None)
        return self._end(handle, goal, result_code(outcome, run.cancel_requested), outcome.message,
                         status=run.last_status)

    # --- result ------------------------------------------------------------------

    def _end(self, handle, goal, code, message, valid=True, status=None):
        q = self._core.measurement().position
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
