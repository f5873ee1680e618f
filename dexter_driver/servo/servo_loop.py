"""The servo loop thread of the driver: paced physics steps, state publication, lockstep with the controller.

The loop runs the driver's servo cycle (:mod:`dexter_driver.servo.servo_cycle`): every
control period it steps the servo core (physics + PID) and writes the encoder
reading to the read server's shared memory; every ``decimation`` steps it takes
the waiting ``joint_command`` messages, publishes ``joint_states``, ``ee_pose``
(and ``/clock`` in fast mode, ``/tf`` every few states) and, in fast mode during
a motion, waits for the command answering that state (lockstep), so that the
closed loop does not depend on the machine's speed. This module supplies what
the cycle leaves to the node: the pacing, the publishers, and the waits on the
wall clock and on ``joint_command``.
With each state it publishes the simulation's true link state on
``ground_truth/joint_states`` and ``ground_truth/ee_pose`` (a simulation
privilege: the real arm measures only its motor encoders).

``joint_states`` and ``/clock`` are always published (the controller and every
sim-time node need them). ``ee_pose``, the ground truth and ``/tf`` are
published only while someone subscribes to them, as image_transport does for
images nobody watches: they cost about half of the loop's publishing, and
nothing in the suite reads them. Who listens is looked up every
``LISTENER_REFRESH_STATES`` states (0.1 s of sim time at 250 Hz), so a new
subscriber gets them from at most that many states after it has matched.

``joint_command`` is taken by this thread itself, from a node of its own that
no executor spins: no hand-over between threads from a state to the command
answering it.
"""

import array
import threading
import time

import rclpy
from builtin_interfaces.msg import Time
from geometry_msgs.msg import PoseStamped
from rosgraph_msgs.msg import Clock
from sensor_msgs.msg import JointState

from dexter_common import topics
from dexter_common.conversions import ns_to_stamp, transform_to_pose_msg
from dexter_common.rcl_wait import EntityWaitSet, take_message
from dexter_interfaces.msg import JointCommand
from dexter_model.kernel import FusedKernel

from .pacing import Pacer
from .raw_states import ClockBytes, JointStateBytes
from .servo_cycle import Lockstep, ServoCycle

#: Node name of the servo loop's own node (takes joint_command).
SERVO_NODE_NAME = "dexter_driver_servo"

#: States between two looks at who subscribes to the optional streams (ee_pose, ground truth, /tf).
LISTENER_REFRESH_STATES = 25


class ServoLoop:
    """Runs the servo cycle in a thread of its own; also the :class:`~.servo_cycle.Waits` of its lockstep.

    Parameters
    ----------
    node : rclpy.node.Node
        The driver node (publishers, context, namespace).
    core : dexter_driver.hardware.core.DriverCore
        The servo core.
    book : dexter_driver.motions.motion.MotionBook
        The motion book (busy, pending, lockstep state).
    gate : dexter_driver.servo.command_gate.CommandGate
        Applies the commands taken.
    settings : dexter_driver.settings.DriverSettings
        Mode, rates and timeouts.
    epoch_ns : int
        Offset added to sim-time stamps (wall time at start in realtime mode, 0 in fast mode), ns.
    control : dexter_driver.sim_control.control.SimulationControl
        Play state, step requests and the jobs run in this thread (resets).
    share : dexter_driver.reads.state_share.StateWriter or None
        Shared encoder reading for the read-server process.
    tf : dexter_driver.servo.tf_publisher.TfPublisher or None
        Publishes /tf from the states (decimated by itself); also names the frame of ee_pose.
    """

    def __init__(self, node, core, book, gate, settings, epoch_ns, control, share=None, tf=None):
        self.node, self.core, self.book, self.gate, self.settings = node, core, book, gate, settings
        self.share = share
        self.control = control
        self.fast = settings.fast
        self.cycle = ServoCycle(core, book, gate, settings, epoch_ns)
        self.decimation = self.cycle.decimation
        self.kinematics = FusedKernel(core.model)  # the state publisher's FK, a few us per call
        self.joint_state_pub = node.create_publisher(JointState, topics.JOINT_STATES, topics.STREAM_DEPTH)
        self.ee_pose_pub = node.create_publisher(PoseStamped, topics.EE_POSE, topics.STREAM_DEPTH)
        self.clock_pub = node.create_publisher(Clock, topics.CLOCK, topics.STREAM_DEPTH) if self.fast else None
        # joint_states and /clock go out as bytes serialised here (raw_states: 5x cheaper than a message).
        self._state_bytes = JointStateBytes(core.model.joint_names)
        self._clock_bytes = ClockBytes()
        self._stamp = Time()
        self._pose_msg = PoseStamped()
        self._pose_msg.header.frame_id = tf.base_frame if tf is not None else "base_link"
        self.truth_state_pub = node.create_publisher(JointState, topics.GROUND_TRUTH_JOINT_STATES, topics.STREAM_DEPTH)
        self.truth_pose_pub = node.create_publisher(PoseStamped, topics.GROUND_TRUTH_EE_POSE, topics.STREAM_DEPTH)
        self._truth_msg = JointState(name=list(core.model.joint_names))
        self._truth_pose_msg = PoseStamped()
        self._truth_pose_msg.header.frame_id = self._pose_msg.header.frame_id
        self.tf = tf
        #: The streams published only while listened to, by key.
        self._optional = {"ee_pose": self.ee_pose_pub, "truth_state": self.truth_state_pub,
                          "truth_pose": self.truth_pose_pub, "tf": tf.tf_pub if tf is not None else None}
        #: Published states; the optional streams' listeners are looked up every LISTENER_REFRESH_STATES.
        self.states = 0
        self._listened = {}
        self._servo_node = rclpy.create_node(SERVO_NODE_NAME, namespace=node.get_namespace(), context=node.context)
        self._command_sub = self._servo_node.create_subscription(JointCommand, topics.JOINT_COMMAND, gate.apply,
                                                                 topics.RELIABLE)
        self._wait_set = EntityWaitSet(node.context, subscriptions=[self._command_sub])
        self.pacer = Pacer(core.period, fast=self.fast, idle_rtf=settings.fast_idle_rtf,
                           max_catch_up_steps=settings.max_catch_up_steps,
                           steps_per_wakeup=settings.steps_per_wakeup or self.decimation)
        #: CPU time of the loop thread: physics + PID + publishing, without the waits, s.
        self.cpu_s = 0.0
        #: States whose command did not come within ``lockstep_timeout`` (fast mode): stepped past without it.
        self.lockstep_timeouts = 0
        self._running = True
        self._thread = threading.Thread(target=self._loop, name="servo-loop", daemon=True)

    def start(self):
        """Start the thread."""
        self._thread.start()

    @property
    def running(self):
        """True until :meth:`close` or a shutdown of the context."""
        return self._running

    def _loop(self):
        try:
            self._run()
        except Exception:  # noqa: BLE001 - a publish racing the shutdown is expected; anything else is not
            if self.node.context.ok():
                raise
        finally:
            if self.share is not None:
                self.share.mark_stopped()

    def _run(self):
        cycle, share, control = self.cycle, self.share, self.control
        cpu_started = time.thread_time()
        while self._running:
            self.pacer.pace(self.core.steps, busy=self._busy_or_closing, wait=self.book.wait_for_change)
            # Paused, stepping or a reset queued: the control grants the step (a reset: pace again first).
            if not control.open and not control.wait_turn(self._is_running):
                continue
            measurement, state = cycle.step()
            if share is not None:
                share.write(measurement.time, measurement.values[0])
            if state:
                self.take()
                stamp_ns = self.publish_state(measurement)
                now = time.thread_time()
                self.cpu_s += now - cpu_started
                if self.fast and cycle.lockstep(stamp_ns, self) is Lockstep.TIMED_OUT:
                    self.lockstep_timeouts += 1
                    self.node.get_logger().warning(
                        f"no joint_command answered the state at t = {measurement.stamp_ns * 1e-9:.3f} s within "
                        f"lockstep_timeout ({self.settings.lockstep_timeout:g} s of wall time; newest applied stamp "
                        f"{self.gate.last_stamp_ns} ns, motion {self.book.active_id()}): stepped past it")
                cpu_started = time.thread_time()

    # --- the waits of the cycle's lockstep (servo_cycle.Waits) ------------------------

    @staticmethod
    def now():
        """Wall seconds (monotonic): the lockstep's timeouts are wall-clock budgets."""
        return time.monotonic()

    def for_book(self, seconds):
        """Block until the motion book changes or ``seconds`` pass."""
        self.book.wait_for_change(seconds)

    def for_command(self, seconds):
        """Block until a joint_command is ready to take or ``seconds`` pass."""
        self._wait_set.wait(seconds * 1e9)

    def take(self):
        """Apply every joint_command that arrived since the last look (a cheap take, no wait)."""
        while True:
            msg = take_message(self._command_sub)
            if msg is None:
                return
            self.gate.apply(msg)

    def _busy_or_closing(self):
        return self.book.busy() or not self._running or not self.control.open

    def _is_running(self):
        return self._running

    def restart(self, reset, q):
        """Loop thread, a job of the simulation control: carry out ``reset`` (a
        :class:`~dexter_driver.sim_control.control.Reset`), the arm at rest at ``q`` (rad) for a state reset;
        then publish the state it leaves at once, so that every node sees it (and a new time line) before any
        request made from it."""
        core = self.core
        if reset.time:
            core.restart_time()
            self.gate.restart_time()
            self.pacer.restart()
            if self.tf is not None:
                self.tf.restart()
        if reset.state:
            core.reset(q)
        core.lifecycle.forget_final_hold()
        m = core.measurement()
        if self.share is not None:
            self.share.write(m.time, m.values[0])
        self.publish_state(m)

    def publish_state(self, m):
        """Publish the state of measurement ``m`` (joint_states, ee_pose, /clock in fast mode); returns its
        stamp, ns."""
        stamp_ns = self.cycle.published(m)
        if not self.node.context.ok():
            self._running = False  # shutting down: the publishers are gone
            return stamp_ns
        stamp = ns_to_stamp(stamp_ns, self._stamp)
        position, velocity, effort = m.values
        self.joint_state_pub.publish(self._state_bytes.pack(stamp.sec, stamp.nanosec, position, velocity, effort))
        if self.clock_pub is not None:
            self.clock_pub.publish(self._clock_bytes.pack(stamp.sec, stamp.nanosec))
        if self.states % LISTENER_REFRESH_STATES == 0:
            self._listened = self._listeners()
        self.states += 1
        listened = self._listened
        if listened["ee_pose"]:
            pose = self._pose_msg
            pose.header.stamp = stamp
            transform_to_pose_msg(self.kinematics.fk(position), pose.pose)
            self.ee_pose_pub.publish(pose)
        if m.truth is not None and (listened["truth_state"] or listened["truth_pose"]):
            self._publish_truth(m, stamp, listened)
        if listened["tf"]:
            self.tf.maybe_publish(stamp, position)
        return stamp_ns

    def _listeners(self):
        """Which optional streams have a subscriber now (matched publishers' subscription counts)."""
        return {key: pub is not None and pub.get_subscription_count() > 0 for key, pub in self._optional.items()}

    def optional_streams(self):
        """Topics of the optional streams published at the moment (each while it has a subscriber)."""
        return [self._optional[key].topic_name for key, on in self._listened.items() if on]

    def _publish_truth(self, m, stamp, listened):
        """The true link angles and rates (no effort: the encoders' message carries the applied torques)
        and the true end-effector pose, each if listened to."""
        position, velocity = m.truth
        if listened["truth_state"]:
            msg = self._truth_msg
            msg.header.stamp = stamp
            msg.position = array.array("d", position)
            msg.velocity = array.array("d", velocity)
            self.truth_state_pub.publish(msg)
        if listened["truth_pose"]:
            pose = self._truth_pose_msg
            pose.header.stamp = stamp
            transform_to_pose_msg(self.kinematics.fk(position), pose.pose)
            self.truth_pose_pub.publish(pose)

    @property
    def alive(self):
        """True while the loop thread runs."""
        return self._thread.is_alive()

    def halt(self, timeout=2.0):
        """Stop the thread (waking a paused loop) and wait up to ``timeout`` s for it."""
        self._running = False
        self.book.wake()
        self.control.wake()
        self._thread.join(timeout=timeout)

    def close(self):
        """Stop the thread and destroy the servo node."""
        self.halt()
        self._servo_node.destroy_node()
