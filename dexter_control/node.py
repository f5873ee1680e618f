"""``dexter_controller``: tracks planned trajectories, commands the driver at the state rate."""

import functools
import math
import sys
import threading

from rclpy.node import Node
from diagnostic_msgs.msg import DiagnosticArray

from dexter_common import topics
from dexter_common.conversions import float_array, stamp_to_ns, tolerances_from_msg, trajectory_points
from dexter_common.drops import DropCounter, drops_status
from dexter_common.parameters import declare_all, declare_config
from dexter_common.runner import run_node
from dexter_interfaces.msg import JointCommand, MotionRequest, MotionStatus, PlannedTrajectory
from dexter_model import RobotModel
from dexter_model.motion_state import ErrorCode, MotionState
from dexter_model.trajectory_goal import resolve_tolerances

from .dynamics import DynamicsModel
from .messages import CommandBytes
from .pairing import MotionPairing, Received
from .plausibility import PublisherWatch, StateHistory
from .settings import ControllerSettings
from .state_intake import StateIntake
from .tracking import Tracker

#: Recent joint states kept to check requests against, ns of their stamps.
HISTORY_NS = 2_000_000_000
#: A forward gap between two joint states longer than this means another driver, ns.
DRIVER_GAP_NS = 1_000_000_000
#: How far a request's start may lie from the measured joint state it was made at, deg.
START_TOLERANCE_DEG = 0.05
#: The topic of each kind of message the pairing drops.
DROP_TOPICS = {Received.REQUEST: topics.MOTION_REQUEST, Received.TRAJECTORY: topics.PLANNED_TRAJECTORY}


def _one_at_a_time(handler):
    """Run ``handler`` under the node's lock: the joint states come in the intake's thread, everything else
    in the executor's, and each message acts on the pairing and the tracker as a whole."""
    @functools.wraps(handler)
    def locked(self, *args):
        with self._lock:
            return handler(self, *args)
    return locked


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
        self.latest_state = None
        self.drops = DropCounter()
        self._lock = threading.Lock()
        self.pairing = MotionPairing(StateHistory(
            span_ns=HISTORY_NS, tolerance=math.radians(START_TOLERANCE_DEG),
            max_velocity=self.model.limits.velocity, driver_gap_ns=DRIVER_GAP_NS,
            lead_ns=int(1e9 / p.rate_hz) - 1))
        self.command_pub = self.create_publisher(JointCommand, topics.JOINT_COMMAND, topics.RELIABLE)
        self.command_bytes = CommandBytes()  # joint_command published as bytes: the message costs 10x more
        self.status_pub = self.create_publisher(MotionStatus, topics.MOTION_STATUS, topics.STATUS)
        self.create_subscription(PlannedTrajectory, topics.PLANNED_TRAJECTORY, self._on_trajectory, topics.RELIABLE)
        self.create_subscription(MotionRequest, topics.MOTION_REQUEST, self._on_request, topics.RELIABLE)
        self.state_writers = PublisherWatch()
        self.state_intake = StateIntake(self, self._on_state)
        # A publisher that went away (its count fell) is noticed on a timer: rclpy's matched-event callback
        # can fail to convert its argument while the node shuts down.
        self.create_timer(0.2, self._watch_state_publishers)
        self.diagnostics_pub = self.create_publisher(DiagnosticArray, topics.DIAGNOSTICS, topics.STREAM_DEPTH)
        self.create_timer(1.0, self._publish_diagnostics)
        self.state_intake.start()
        self.get_logger().info(f"Dexter controller up: {p.mode}")

    def _drop(self, topic, reason, detail=""):
        self.drops.drop(topic, reason, detail)
        self.get_logger().warning(f"{topic} dropped: {reason.value} ({detail})", throttle_duration_sec=1.0)

    @_one_at_a_time
    def _on_trajectory(self, msg):
        if msg.success:
            self._apply(self.pairing.trajectory(msg.motion_id, stamp_to_ns(msg.stamp), msg))

    @_one_at_a_time
    def _on_request(self, msg):
        if msg.type == MotionRequest.TYPE_STOP:
            status = self.tracker.stop(msg.motion_id)
            if status is not None:
                self._publish_status(status, msg.stamp)
            return
        self._apply(self.pairing.request(msg.motion_id, stamp_to_ns(msg.stamp), msg.start_position))

    def _apply(self, pairing, state=None):
        """Act on what a message changed, then track ``state`` (a joint state just received).

        Without one, the newest state received is tracked when a motion has started: the motion starts at
        the first state after its request, and when its trajectory comes after that state, the state is
        answered now (in fast mode the driver waits for its command). Each motion is tracked once a state.
        A motion that preempts one which has answered that state answers it too: the driver may have taken
        the new motion's ACCEPTED status (another topic) before the old command, which it then drops; else
        it drops the new one as stale.
        """
        for dropped in pairing.dropped:
            self._drop(DROP_TOPICS[dropped.received], dropped.reason,
                       f"motion {dropped.motion_id}" + (f": {dropped.detail}" if dropped.detail else ""))
        if pairing.abandoned:
            if self.tracker.active:
                self.get_logger().warning(f"motion {self.tracker.motion.motion_id} abandoned: joint_states "
                                          "come from a new driver (it was restarted)")
            self.tracker.abandon()
        for trajectory in pairing.started:
            self._start(trajectory)
        if state is None and pairing.started:
            state = self.latest_state
        if state is not None:
            self._track(state)

    def _start(self, msg):
        """Start tracking the planned trajectory ``msg`` (its request has been seen)."""
        points = trajectory_points(msg.trajectory)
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
            preempted, accepted = self.tracker.start(
                msg.motion_id, cartesian, points.times, *(points.matrix(name) for name in
                                                          ("positions", "velocities", "accelerations")),
                j0_fixed=msg.type == MotionRequest.TYPE_CARTESIAN_J0, tolerances=tolerances, start_time=start_time)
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

    @_one_at_a_time
    def _watch_state_publishers(self):
        self.state_writers.lost(self.state_intake.publisher_count())

    @_one_at_a_time
    def _on_state(self, msg):
        self.latest_state = msg
        new_driver = self.state_writers.state(self.state_intake.publisher_count())
        self._apply(self.pairing.state(stamp_to_ns(msg.stamp), msg.position, new_driver), msg)

    def _track(self, msg):
        """One tracker step at the joint state ``msg`` (a StateSample), if the running motion is tracked there."""
        stamp_ns = stamp_to_ns(msg.stamp)
        if not self.tracker.active or not self.pairing.tracks(stamp_ns):
            return
        # Decimation to rate_hz; a state this motion has been updated at already is not tracked twice.
        if self.last_update_ns is not None and 0 <= stamp_ns - self.last_update_ns < self.min_spacing_ns:
            return
        motion_id = self.tracker.motion.motion_id
        command, status = self.tracker.update(stamp_ns * 1e-9, msg.position, msg.velocity)
        self.last_update_ns = stamp_ns
        if command is not None:
            self.command_pub.publish(self.command_bytes.pack(command, motion_id, msg.stamp.sec, msg.stamp.nanosec))
        if status is not None:
            self._publish_status(status, msg.stamp)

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

    @_one_at_a_time
    def _publish_diagnostics(self):
        stamp = self.get_clock().now().to_msg()
        self.diagnostics_pub.publish(drops_status(f"{self.get_fully_qualified_name()}: received messages",
                                                  self.drops, stamp))

    @property
    def failure(self):
        """What stopped the node on an error in its state intake, or "" (the process then exits 1)."""
        return self.state_intake.failure

    def close(self):
        """Stop the state intake, then release the dynamics model."""
        self.state_intake.close()
        self.dynamics.close()


def main(args=None):
    """Console entry point ``dexter_controller``."""
    return run_node(ControllerNode, args)


if __name__ == "__main__":
    sys.exit(main())
