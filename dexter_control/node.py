"""``dexter_controller``: tracks planned trajectories, commands the driver at the state rate."""

import sys

import numpy as np
from rclpy.node import Node
from rclpy.qos import HistoryPolicy, QoSProfile, ReliabilityPolicy
from sensor_msgs.msg import JointState

from dexter_common.conversions import float_array, stamp_to_ns
from dexter_common.parameters import Param, declare_all, declare_config
from dexter_common.runner import run_node
from dexter_interfaces.msg import JointCommand, MotionRequest, MotionStatus, PlannedTrajectory
from dexter_model import RobotModel

from .dynamics import DynamicsModel
from .laws import MODES
from .tracking import Tracker

RELIABLE = QoSProfile(depth=10, reliability=ReliabilityPolicy.RELIABLE, history=HistoryPolicy.KEEP_LAST)


def controller_parameters(config):
    """Parameter specifications of ``dexter_controller``; defaults from the config's ``controller`` section."""
    c = config["controller"]
    return [
        Param("mode", c["mode"], "feed-forward: pd_gravity, computed_torque or pid_only", choices=MODES),
        Param("rate_hz", float(c["rate_hz"]), "command rate, Hz: one command per joint_states sample at most",
              low=1.0, high=1000.0),
        Param("horizon_samples", int(c["horizon_samples"]), "reference samples per joint_command", low=1, high=100),
        Param("cartesian_gain", float(c["cartesian_gain_1_s"]),
              "operational-space correction of Cartesian moves: velocity gain K, 1/s", low=0.0, high=100.0),
        Param("cartesian_position_gain", float(c["cartesian_position_gain"]),
              "operational-space correction: position gain k_p, dimensionless (both 0 = off)", low=0.0, high=5.0),
        Param("payload", False, "the controller's dynamics model includes the configured payload"),
        Param("status_period", float(c["status_period_s"]), "spacing of EXECUTING reports, s of sim time",
              low=0.001, high=10.0),
    ]


class ControllerNode(Node):
    """ROS adapter around :class:`~dexter_control.tracking.Tracker`."""

    def __init__(self):
        super().__init__("dexter_controller", namespace="dexter")
        self.model = RobotModel.from_yaml(declare_config(self))
        p = declare_all(self, controller_parameters(self.model.config))
        self.dynamics = DynamicsModel(self.model, payload=p["payload"])
        self.tracker = Tracker.from_config(self.model, self.dynamics, mode=p["mode"], rate_hz=p["rate_hz"],
                                           horizon_samples=p["horizon_samples"], cartesian_gain=p["cartesian_gain"],
                                           cartesian_position_gain=p["cartesian_position_gain"],
                                           status_period=p["status_period"])
        self.min_spacing_ns = int(1e9 / p["rate_hz"]) - 1000
        self.last_update_ns = None
        self.last_motion_id = 0
        self.latest_state = None
        self.start_after_ns = 0
        self.command_pub = self.create_publisher(JointCommand, "joint_command", RELIABLE)
        self.status_pub = self.create_publisher(MotionStatus, "motion_status", RELIABLE)
        self.create_subscription(PlannedTrajectory, "planned_trajectory", self._on_trajectory, RELIABLE)
        self.create_subscription(MotionRequest, "motion_request", self._on_request, RELIABLE)
        self.create_subscription(JointState, "joint_states", self._on_state, 1)
        self.get_logger().info(f"Dexter controller up: {p['mode']}")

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
        try:
            preempted, accepted = self.tracker.start(msg.motion_id, cartesian, times, Q, QD, QDD,
                                                     j0_fixed=msg.type == MotionRequest.TYPE_CARTESIAN_J0)
        except ValueError as error:
            rejected = MotionStatus(motion_id=msg.motion_id, state=MotionStatus.REJECTED,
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
        msg = MotionStatus(motion_id=status.motion_id, state=status.state, progress=float(status.progress),
                           time_remaining=float(status.time_remaining),
                           tracking_error=status.tracking_error.tolist(),
                           max_tracking_error=float(status.max_tracking_error), message=status.message)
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
