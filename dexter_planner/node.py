"""``dexter_planner``: motion requests in, time-parameterised joint trajectories out."""

import sys
import time
from collections import OrderedDict

import numpy as np
from rclpy.node import Node
from trajectory_msgs.msg import JointTrajectoryPoint

from dexter_common import topics
from dexter_common.conversions import pose_msg_to_transform, seconds_to_duration, trajectory_points
from dexter_common.parameters import declare_all, declare_config
from dexter_common.runner import run_node
from dexter_interfaces.msg import MotionRequest, MotionStatus, PlannedTrajectory
from dexter_model import RobotModel
from dexter_model.motion_state import ErrorCode, MotionState

from .ik import IKSolver
from .planning import Plan, plan_cartesian_move, plan_followed_trajectory, plan_joint_move
from .settings import PlannerSettings

#: Answers kept for re-sent requests (each with the request it answers).
ANSWERS_KEPT = 8


class PlannerNode(Node):
    """ROS adapter around :mod:`dexter_planner.planning`."""

    def __init__(self):
        super().__init__("dexter_planner", namespace="dexter")
        self.model = RobotModel.from_yaml(declare_config(self))
        self.settings = declare_all(self, PlannerSettings, self.model.config)
        self.ik = IKSolver(self.model)
        self._answered = OrderedDict()
        self.trajectory_pub = self.create_publisher(PlannedTrajectory, topics.PLANNED_TRAJECTORY, topics.RELIABLE)
        self.status_pub = self.create_publisher(MotionStatus, topics.MOTION_STATUS, topics.STATUS)
        self.create_subscription(MotionRequest, topics.MOTION_REQUEST, self._on_request, topics.RELIABLE)
        self.get_logger().info("Dexter planner up")

    def _start_position(self, request):
        # The driver puts the measured (encoder) state in every request: planning starts from it, and
        # the planner needs no joint_states subscription of its own (250 messages per simulated second).
        if len(request.start_position) == self.model.n:
            return np.asarray(request.start_position, dtype=float)
        return None

    def plan(self, request):
        """Plan one request; returns a :class:`~dexter_planner.planning.Plan`."""
        q_start = self._start_position(request)
        if q_start is None:
            return Plan(False, f"start_position needs {self.model.n} values (the measured joint positions), "
                               f"got {len(request.start_position)}", error_code=ErrorCode.INVALID_GOAL)
        if request.type == MotionRequest.TYPE_JOINT:
            if len(request.goal_position) != self.model.n:
                return Plan(False, f"goal_position needs {self.model.n} values, got {len(request.goal_position)}",
                            error_code=ErrorCode.INVALID_GOAL)
            return plan_joint_move(self.model, q_start, np.asarray(request.goal_position), request.velocity,
                                   request.profile, self.settings)
        if request.type in (MotionRequest.TYPE_CARTESIAN, MotionRequest.TYPE_CARTESIAN_J0):
            j0 = request.goal_j0 if request.type == MotionRequest.TYPE_CARTESIAN_J0 else None
            return plan_cartesian_move(self.model, self.ik, q_start, pose_msg_to_transform(request.goal_pose),
                                       request.goal_elbow, request.velocity, j0_goal=j0, settings=self.settings)
        if request.type == MotionRequest.TYPE_TRAJECTORY:
            return self._plan_trajectory(request.trajectory, q_start)
        return Plan(False, f"unknown request type {request.type}", error_code=ErrorCode.INVALID_GOAL)

    def _plan_trajectory(self, trajectory, q_start):
        """TYPE_TRAJECTORY: the driver has checked the points and put every joint in the model's order."""
        if list(trajectory.joint_names) != list(self.model.joint_names):
            return Plan(False, f"trajectory.joint_names must be {', '.join(self.model.joint_names)} in this order "
                               f"(got {', '.join(trajectory.joint_names)})", error_code=ErrorCode.INVALID_JOINTS)
        points = trajectory_points(trajectory)
        try:
            Q, QD, QDD = (points.matrix(name) for name in ("positions", "velocities", "accelerations"))
        except ValueError as error:
            return Plan(False, f"ragged trajectory points: {error}", error_code=ErrorCode.INVALID_GOAL)
        if Q is None:
            return Plan(False, "the trajectory has no points with positions", error_code=ErrorCode.INVALID_GOAL)
        return plan_followed_trajectory(self.model, points.times, Q, QD, QDD, q_start, self.settings)

    def _on_request(self, request):
        if request.type == MotionRequest.TYPE_STOP:
            return
        # A repeated request (equal in every field, the motion id included) is the driver re-sending one
        # not yet answered: the answer is published again, not planned again (a slow plan would otherwise
        # pile re-sends up behind it).
        answered = self._answered.get(request.motion_id)
        if answered is not None and answered[0] == request:
            for msg in answered[1]:
                (self.status_pub if isinstance(msg, MotionStatus) else self.trajectory_pub).publish(msg)
            return
        started = time.perf_counter()
        plan = self.plan(request)
        elapsed_ms = 1000.0 * (time.perf_counter() - started)
        sent = []
        msg = PlannedTrajectory(motion_id=request.motion_id, type=request.type, success=plan.success)
        msg.stamp = request.stamp
        if plan.success:
            msg.message = f"{plan.summary}; planned in {elapsed_ms:.0f} ms"
            msg.duration = plan.duration
            # A followed trajectory keeps its start time (0: at once); the others start at the request.
            is_trajectory = request.type == MotionRequest.TYPE_TRAJECTORY
            msg.trajectory.header.stamp = request.trajectory.header.stamp if is_trajectory else request.stamp
            if is_trajectory:
                msg.tolerances = request.tolerances
            msg.trajectory.joint_names = list(self.model.joint_names)
            msg.trajectory.points = [
                JointTrajectoryPoint(positions=q.tolist(), velocities=qd.tolist(), accelerations=qdd.tolist(),
                                     time_from_start=seconds_to_duration(t))
                for t, q, qd, qdd in zip(plan.times, plan.positions, plan.velocities, plan.accelerations)
            ]
        else:
            msg.message = plan.reason
            self.get_logger().warning(f"motion {request.motion_id} refused: {plan.reason}")
            status = MotionStatus(motion_id=request.motion_id, state=MotionState.REJECTED,
                                  error_code=plan.error_code, message=f"planner refused the motion: {plan.reason}")
            status.stamp = request.stamp
            self.status_pub.publish(status)
            sent.append(status)
        self.trajectory_pub.publish(msg)
        sent.append(msg)
        self._answered[request.motion_id] = (request, sent)
        while len(self._answered) > ANSWERS_KEPT:
            self._answered.popitem(last=False)


def main(args=None):
    """Console entry point ``dexter_planner``."""
    return run_node(PlannerNode, args)


if __name__ == "__main__":
    sys.exit(main())
