"""``dexter_planner``: motion requests in, time-parameterised joint trajectories out."""

import math
import sys
import time

import numpy as np
from builtin_interfaces.msg import Duration
from rclpy.node import Node
from rclpy.qos import HistoryPolicy, QoSProfile, ReliabilityPolicy
from trajectory_msgs.msg import JointTrajectoryPoint

from dexter_common.conversions import pose_msg_to_transform
from dexter_common.parameters import Param, declare_all, declare_config
from dexter_common.runner import run_node
from dexter_interfaces.msg import MotionRequest, MotionStatus, PlannedTrajectory
from dexter_model import RobotModel
from dexter_model.motion_state import ErrorCode, MotionState

from .ik import IKSolver
from .planning import PROFILES, Plan, PlannerSettings, plan_cartesian_move, plan_joint_move

RELIABLE = QoSProfile(depth=10, reliability=ReliabilityPolicy.RELIABLE, history=HistoryPolicy.KEEP_LAST)


def planner_parameters(config):
    """Parameter specifications of ``dexter_planner``."""
    limits, planner = config["limits"], config["planner"]
    return [
        Param("sample_rate_hz", float(planner["sample_rate_hz"]),
              "rate of the trajectory samples and of the IK along Cartesian paths, Hz", low=10.0, high=1000.0),
        Param("default_profile", planner["default_profile"], "joint time law when a request names none",
              choices=PROFILES),
        Param("max_cartesian_speed_m_s", float(limits["max_cartesian_speed_m_s"]),
              "end-effector speed at velocity ratio 1, m/s", low=0.001, high=2.0),
        Param("max_angular_speed_deg_s", float(limits["max_angular_speed_deg_s"]),
              "end-effector (and elbow) angular speed at velocity ratio 1, deg/s", low=0.1, high=360.0),
        Param("max_joint_step_deg", float(planner["max_joint_step_deg"]),
              "largest joint change between two IK samples of a Cartesian path before the plan is refused, deg",
              low=0.01, high=90.0),
    ]


def _duration(seconds):
    sec, nanosec = divmod(int(round(seconds * 1e9)), 1_000_000_000)
    return Duration(sec=sec, nanosec=nanosec)


class PlannerNode(Node):
    """ROS adapter around :mod:`dexter_planner.planning`."""

    def __init__(self):
        super().__init__("dexter_planner", namespace="dexter")
        self.model = RobotModel.from_yaml(declare_config(self))
        p = declare_all(self, planner_parameters(self.model.config))
        self.settings = PlannerSettings(
            sample_period_s=1.0 / p["sample_rate_hz"],
            default_profile=p["default_profile"],
            max_cartesian_speed_m_s=p["max_cartesian_speed_m_s"],
            max_angular_speed_rad_s=math.radians(p["max_angular_speed_deg_s"]),
            max_joint_step_rad=math.radians(p["max_joint_step_deg"]),
        )
        self.ik = IKSolver(self.model)
        self.trajectory_pub = self.create_publisher(PlannedTrajectory, "planned_trajectory", RELIABLE)
        self.status_pub = self.create_publisher(MotionStatus, "motion_status", RELIABLE)
        self.create_subscription(MotionRequest, "motion_request", self._on_request, RELIABLE)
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
        return Plan(False, f"unknown request type {request.type}", error_code=ErrorCode.INVALID_GOAL)

    def _on_request(self, request):
        # A repeated motion id is the driver re-sending an unanswered request: plan it again.
        if request.type == MotionRequest.TYPE_STOP:
            return
        started = time.perf_counter()
        plan = self.plan(request)
        elapsed_ms = 1000.0 * (time.perf_counter() - started)
        msg = PlannedTrajectory(motion_id=request.motion_id, type=request.type, success=plan.success)
        msg.stamp = request.stamp
        if plan.success:
            msg.message = f"{plan.summary}; planned in {elapsed_ms:.0f} ms"
            msg.duration = plan.duration
            msg.trajectory.header.stamp = request.stamp
            msg.trajectory.joint_names = list(self.model.joint_names)
            msg.trajectory.points = [
                JointTrajectoryPoint(positions=q.tolist(), velocities=qd.tolist(), accelerations=qdd.tolist(),
                                     time_from_start=_duration(t))
                for t, q, qd, qdd in zip(plan.times, plan.positions, plan.velocities, plan.accelerations)
            ]
        else:
            msg.message = plan.reason
            self.get_logger().warning(f"motion {request.motion_id} refused: {plan.reason}")
            status = MotionStatus(motion_id=request.motion_id, state=MotionState.REJECTED,
                                  error_code=plan.error_code, message=f"planner refused the motion: {plan.reason}")
            status.stamp = request.stamp
            self.status_pub.publish(status)
        self.trajectory_pub.publish(msg)


def main(args=None):
    """Console entry point ``dexter_planner``."""
    return run_node(PlannerNode, args)


if __name__ == "__main__":
    sys.exit(main())
