"""``dexter_controller``: tracks planned trajectories, commands the driver at the state rate."""

import sys

import numpy as np
from rclpy.node import Node
from sensor_msgs.msg import JointState

from dexter_common import topics
from dexter_common.conversions import float_array, stamp_to_ns, tolerances_from_msg
from dexter_common.parameters import declare_all, declare_config
from dexter_common.runner import run_node
from dexter_interfaces.msg import JointCommand, MotionRequest, MotionStatus, PlannedTrajectory
from dexter_model import RobotModel
from dexter_model.motion_state import ErrorCode, MotionState
from dexter_model.trajectory_goal import resolve_tolerances

from .dynamics import DynamicsModel
from .settings import ControllerSettings
from .tracking import Tracker

class ControllerNode(Node):
    """ROS adapter around :class:`~dexter_control.tracking.Tracker`."""

    def __init__(self):
        super().__init__("dexter_controller", namespace="dexter")
        self.model = RobotModel.from_yaml(declare_config(self))
        p = declare_all(self, ControllerSettings, self.model.config)
        self.settings = p
        self.dynamics = DynamicsModel(self.model, payload=p.payload)
        self.tracker = Tracker.from_settings(self.model, self.dynamics, p)
        self.min_spacing_ns = int(1e9 / p.rate_hz) - 1000
        self.last_update_ns = None
        self.last_motion_id = 0
        self.latest_state = None
        self.start_after_ns = 0
        self.command_pub = self.create_publisher(JointCommand, topics.JOINT_COMMAND, topics.RELIABLE)
        self.status_pub = self.create_publisher(MotionStatus, topics.MOTION_STATUS, topics.STATUS)
        self.create_subscription(PlannedTrajectory, topics.PLANNED_TRAJECTORY, self._on_trajectory, topics.RELIABLE)
        self.create_subscription(MotionRequest, topics.MOTION_REQUEST, self._on_request, topics.RELIABLE)
        self.create_subscription(JointState, topics.JOINT_STATES, self._on_state, 1)
        self.get_logger().info(f"Dexter controller up: {p.mode}")

    def _on_trajectory(self, msg):
        # A repeated motion id is the same motion planned again (the driver re-sends unanswered requests).
        if not msg.success or msg.motion_id == self.last_motion_id:
            return
        self.last_motion_id = msg.motion_id
        points = msg.trajectory.points
        times = np.array([pt.time_from_start.sec + 1e-9 * pt.time_from_start.nanosec for pt in points])
        Q = np.array([pt.positions for pt in points])
        QD = np.array([pt.velocities for pt in points])
        QDD = np.array([pt.accelerations for pt in points])
        cartesian = msg.type in (MotionRequest.TYPE_CARTESIAN, MotionRequest.TYPE_CARTESIAN_J0)
        tolerances = start_time = None
        try:
            if msg.type == MotionRequest.TYPE_TRAJECTORY:
                # A followed trajectory: the goal's tolerances over the configured defaults (JTC rule), and
                # its own start time when it has one.
                tolerances = resolve_tolerances(self.tracker.default_tolerances(),
                                                tolerances_from_msg(msg.tolerances, self.model.n))
                start_ns = stamp_to_ns(msg.trajectory.header.stamp)
                start_time = start_ns * 1e-9 if start_ns else None
            preempted, accepted = self.tracker.start(msg.motion_id, cartesian, times, Q, QD, QDD,
                                                     j0_fixed=msg.type == MotionRequest.TYPE_CARTESIAN_J0,
                                                     tolerances=tolerances, start_time=start_time)
        except ValueError as error:
            rejected = MotionStatus(motion_id=msg.motion_id, state=MotionState.REJECTED,
                                    error_code=ErrorCode.INVALID_GOAL,
                                    message=f"controller refused the trajectory: {error}")
            rejected.stamp = msg.stamp
            self.status_pub.publish(rejected)
            return
        for status in (preempted, accepted):
            if status is not None:
                self._publish_status(status, msg.stamp)
        self.last_update_ns = None
        # The motion starts at the first state sampled at or after its request. In fast mode the
        # driver waits at that state, whether it arrived here before this trajectory or arrives after.
        self.start_after_ns = stamp_to_ns(msg.stamp)
        if self.latest_state is not None:
            self._on_state(self.latest_state)

    def _on_request(self, msg):
        if msg.type == MotionRequest.TYPE_STOP:
            status = self.tracker.stop(msg.motion_id)
            if status is not None:
                self._publish_status(status, msg.stamp)

    def _on_state(self, msg):
        self.latest_state = msg
        if not self.tracker.active:
            return
        stamp_ns = stamp_to_ns(msg.header.stamp)
        if stamp_ns < self.start_after_ns:
            return
        if self.last_update_ns is not None and 0 < stamp_ns - self.last_update_ns < self.min_spacing_ns:
            return
        motion_id = self.tracker.motion.motion_id
        command, status = self.tracker.update(stamp_ns * 1e-9, np.asarray(msg.position), np.asarray(msg.velocity))
        self.last_update_ns = stamp_ns
        if command is not None:
            out = JointCommand(motion_id=motion_id)
            out.stamp = msg.header.stamp
            if command.hold:
                out.mode = JointCommand.MODE_HOLD
                if command.hold_position is not None:
                    out.position = command.hold_position.tolist()
            else:
                out.mode = JointCommand.MODE_TRACK
                out.sample_times = float_array(command.sample_times)
                out.position = float_array(command.position)
                out.velocity = float_array(command.velocity)
                out.effort = float_array(command.effort)
            self.command_pub.publish(out)
        if status is not None:
            self._publish_status(status, msg.header.stamp)

    def _publish_status(self, status, stamp):
        msg = MotionStatus(motion_id=status.motion_id, state=status.state, error_code=status.error_code,
                           progress=float(status.progress),
                           time_remaining=float(status.time_remaining),
                           tracking_error=status.tracking_error.tolist(),
                           max_tracking_error=float(status.max_tracking_error), message=status.message)
        if status.desired_position is not None:
            msg.desired_position = float_array(status.desired_position)
            msg.desired_velocity = float_array(status.desired_velocity)
            msg.actual_position = float_array(status.actual_position)
            msg.actual_velocity = float_array(status.actual_velocity)
        msg.stamp = stamp
        self.status_pub.publish(msg)

    def close(self):
        """Release the dynamics model."""
        self.dynamics.close()


def main(args=None):
    """Console entry point ``dexter_controller``."""
    return run_node(ControllerNode, args)


if __name__ == "__main__":
    sys.exit(main())
