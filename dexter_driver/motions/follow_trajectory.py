"""The ``arm_controller/follow_joint_trajectory`` action (control_msgs/FollowJointTrajectory) of the driver.

What MoveIt's ``moveit_simple_controller_manager`` talks to (controller
``arm_controller``, ``action_ns: follow_joint_trajectory``), with the
semantics of joint_trajectory_controller where they are documented (README,
"FollowJointTrajectory"):

- every goal is accepted, then checked at once against the measured state by
  :func:`dexter_model.trajectory_goal.check_trajectory_goal`; a goal that fails
  ends ABORTED with ``INVALID_GOAL``, ``INVALID_JOINTS`` or
  ``OLD_HEADER_TIMESTAMP`` and an ``error_string`` naming the point, the joint
  and the limit (a rejected goal could carry neither), and leaves a running
  goal alone;
- a valid goal becomes a ``TYPE_TRAJECTORY`` motion request (planner: spline
  through the points; controller: tracking with the goal's tolerances), run
  by the driver's :class:`~dexter_driver.motions.moves.MoveRunner` like every move;
- a new valid goal preempts the running goal (ABORTED, ``INVALID_GOAL``, as
  joint_trajectory_controller on Jazzy does); a Dexter service move running
  refuses it (busy), and the Dexter services refuse to start while a goal runs;
- feedback (desired, actual, error) at every EXECUTING status of the motion
  (every ``feedback_period_s`` of sim time, 50 Hz by default);
- cancel: controlled stop (each joint decelerates at its limit), then the goal
  ends CANCELED with ``SUCCESSFUL`` and an empty result code, as JTC does.
"""

from control_msgs.action import FollowJointTrajectory
from rclpy.action import ActionServer, CancelResponse, GoalResponse
from trajectory_msgs.msg import JointTrajectoryPoint

from dexter_common import topics
from dexter_common.conversions import (POINT_FIELDS, duration_to_seconds, float_array, ns_to_stamp,
                                       seconds_to_duration, stamp_to_ns, tolerances_to_msg, trajectory_points)
from dexter_interfaces.msg import MotionRequest, MotionStatus
from dexter_model.motion_state import ErrorCode
from dexter_model.trajectory_goal import GoalPoint, JointToleranceSpec, check_trajectory_goal

from .goal_run import GoalRun, cancel_run

Result = FollowJointTrajectory.Result

#: What a preempted goal ends with (joint_trajectory_controller on Jazzy: ABORTED, INVALID_GOAL).
PREEMPTED_MESSAGE = "preempted: a newer FollowJointTrajectory goal replaced this one"
CANCELED_MESSAGE = "canceled: controlled stop, arm holding"
CANCELED_BEFORE_START = "canceled before it started; nothing moved"


def goal_points(trajectory):
    """The points of a JointTrajectory as :class:`GoalPoint` values (no ROS types)."""
    points = trajectory_points(trajectory)
    fields = [[tuple(row.tolist()) for row in getattr(points, name)] for name in POINT_FIELDS]
    return [GoalPoint(float(t), *values) for t, *values in zip(points.times, *fields)]


def tolerance_specs(tolerances):
    """control_msgs/JointTolerance[] as :class:`JointToleranceSpec` values."""
    return [JointToleranceSpec(t.name, t.position, t.velocity, t.acceleration) for t in tolerances]


def trajectory_request(model, checked):
    """The ``TYPE_TRAJECTORY`` MotionRequest of a checked goal (a successful TrajectoryGoal)."""
    request = MotionRequest(type=MotionRequest.TYPE_TRAJECTORY)
    request.trajectory.joint_names = list(model.joint_names)
    if checked.start_ns:
        ns_to_stamp(checked.start_ns, request.trajectory.header.stamp)
    points = []
    for k, t in enumerate(checked.times):
        point = JointTrajectoryPoint(positions=float_array(checked.positions[k]),
                                     time_from_start=seconds_to_duration(t))
        if checked.velocities is not None:
            point.velocities = float_array(checked.velocities[k])
        if checked.accelerations is not None:
            point.accelerations = float_array(checked.accelerations[k])
        points.append(point)
    request.trajectory.points = points
    tolerances_to_msg(checked.tolerances, request.tolerances)
    return request


def feedback_of(joint_names, status):
    """The FollowJointTrajectory feedback of an EXECUTING MotionStatus (None when it carries no reference)."""
    n = len(joint_names)
    if len(status.desired_position) != n or len(status.actual_position) != n:
        return None
    feedback = FollowJointTrajectory.Feedback(joint_names=list(joint_names))
    feedback.header.stamp = status.stamp
    feedback.desired.positions = status.desired_position
    feedback.desired.velocities = status.desired_velocity
    feedback.actual.positions = status.actual_position
    feedback.actual.velocities = status.actual_velocity
    feedback.error.positions = [d - a for d, a in zip(status.desired_position, status.actual_position)]
    feedback.error.velocities = [d - a for d, a in zip(status.desired_velocity, status.actual_velocity)]
    return feedback


class FollowTrajectoryServer:
    """The action server; one instance per driver node.

    Parameters
    ----------
    node : rclpy.node.Node
        The driver node.
    model : dexter_model.RobotModel
        Robot (joint names and limits).
    core : dexter_driver.hardware.core.DriverCore
        The servo core (measured state).
    moves : dexter_driver.motions.moves.MoveRunner
        Runs the motion.
    start_tolerance : float
        Largest distance of a first point at time 0 from the measured position, rad.
    epoch_ns : int
        Offset of the driver's stamps (0 in fast mode), ns: the clock of ``header.stamp``.
    callback_group : rclpy.callback_groups.CallbackGroup
        The driver's reentrant group (the execution awaits the motion's end).
    """

    def __init__(self, node, model, core, moves, start_tolerance, epoch_ns, callback_group):
        self.model, self.core, self.moves = model, core, moves
        self.start_tolerance = float(start_tolerance)
        self.epoch_ns = int(epoch_ns)
        self._log = node.get_logger()
        #: goal uuid (bytes) -> its GoalRun, while the goal executes.
        self._runs = {}
        self.server = ActionServer(node, FollowJointTrajectory, topics.FOLLOW_JOINT_TRAJECTORY,
                                   execute_callback=self._execute, goal_callback=lambda _: GoalResponse.ACCEPT,
                                   cancel_callback=self._cancel, callback_group=callback_group,
                                   feedback_pub_qos_profile=topics.STATUS)

    def check(self, goal):
        """Check a goal against the measured state; returns a TrajectoryGoal."""
        m = self.core.measurement()
        return check_trajectory_goal(
            self.model, goal.trajectory.joint_names, goal_points(goal.trajectory), m.position,
            self.epoch_ns + m.stamp_ns, self.start_tolerance, stamp_to_ns(goal.trajectory.header.stamp),
            tolerance_specs(goal.path_tolerance), tolerance_specs(goal.goal_tolerance),
            duration_to_seconds(goal.goal_time_tolerance),
            len(goal.component_path_tolerance) + len(goal.component_goal_tolerance),
            len(goal.multi_dof_trajectory.joint_names))

    async def _execute(self, goal_handle):
        key = bytes(goal_handle.goal_id.uuid)
        run = self._runs[key] = GoalRun()
        try:
            if goal_handle.is_cancel_requested or run.cancel_requested:  # canceled before it started
                goal_handle.canceled()
                return Result(error_code=Result.SUCCESSFUL, error_string=CANCELED_BEFORE_START)
            checked = self.check(goal_handle.request)
            if not checked.success:
                self._log.warning(f"FollowJointTrajectory goal refused: {checked.reason}")
                goal_handle.abort()
                return Result(error_code=int(checked.error_code), error_string=checked.reason)

            def on_status(status):
                if status.state == MotionStatus.EXECUTING and goal_handle.is_active:
                    feedback = feedback_of(self.model.joint_names, status)
                    if feedback is not None:
                        goal_handle.publish_feedback(feedback)

            def on_open(motion_id):
                if run.opened(motion_id):  # canceled in between: stopped before it is requested
                    self.moves.stop(CANCELED_BEFORE_START, motion_id=motion_id)

            outcome = await self.moves.run(trajectory_request(self.model, checked), 1.0, True, replaces=True,
                                           on_open=on_open, on_status=on_status)
        finally:
            self._runs.pop(key, None)
        return self._finish(goal_handle, outcome, run.cancel_requested)

    def _finish(self, goal_handle, outcome, canceled):
        """End the goal the way the motion ended; returns its Result."""
        if outcome.success:
            goal_handle.succeed()
            return Result(error_code=Result.SUCCESSFUL, error_string=outcome.message)
        if canceled and outcome.error_code == ErrorCode.STOPPED_BY_REQUEST and goal_handle.is_cancel_requested:
            goal_handle.canceled()
            return Result(error_code=Result.SUCCESSFUL, error_string=outcome.message)
        goal_handle.abort()
        if outcome.error_code == ErrorCode.PREEMPTED_BY_NEWER:
            return Result(error_code=Result.INVALID_GOAL, error_string=PREEMPTED_MESSAGE)
        # FollowJointTrajectory's own codes (0..-5) keep their meaning; below -5 they are the suite's
        # (dexter_interfaces/msg/MotionStatus), e.g. -12 stopped by the stop service, -15 busy.
        return Result(error_code=int(outcome.error_code), error_string=outcome.message)

    def _cancel(self, goal_handle):
        # Only this goal's motion is stopped: a preempted goal's cancel leaves its successor alone
        # (MoveRunner.stop does nothing unless that motion is the running one).
        cancel_run(self._runs, bytes(goal_handle.goal_id.uuid), self.moves.stop, CANCELED_MESSAGE)
        return CancelResponse.ACCEPT

    def destroy(self):
        """Remove the action server from the node."""
        self.server.destroy()
