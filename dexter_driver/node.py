"""``dexter_driver``: the hardware node. Simulated Dexter, joint servos, Dexter services.

Threads: the servo loop runs in its own thread (physics + PID every control
period, state publication at ``state_rate_hz`` of sim time); the executor
thread serves the move services, ``stop`` and the subscriptions. They share
only :class:`~dexter_driver.core.DriverCore` (lock-protected hand-over) and
the motion book-keeping below, so service handling never blocks the loop.

``read_arm_q`` and ``read_arm_c`` are answered by a helper process
(:mod:`dexter_driver.read_server`) from the encoder reading the loop writes
to shared memory every step: a read then never waits for the loop's share of
the GIL. ``read_server:=node`` serves them from this node instead.
"""

import array
import os
import subprocess
import sys
import threading
import time

import numpy as np
from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus, KeyValue
from geometry_msgs.msg import PoseStamped
import rclpy
from rclpy.callback_groups import ReentrantCallbackGroup
from rclpy.impl.implementation_singleton import rclpy_implementation
from rclpy.node import Node
from rclpy.qos import QoSProfile, ReliabilityPolicy, HistoryPolicy
from rosgraph_msgs.msg import Clock
from sensor_msgs.msg import JointState
from std_srvs.srv import Trigger

from dexter_common.conversions import ns_to_stamp, stamp_to_ns, transform_to_pose_msg
from dexter_common.parameters import declare_all, declare_config
from dexter_common.runner import run_node
from dexter_interfaces.msg import JointCommand, MotionRequest, MotionStatus
from dexter_interfaces.srv import MoveArmC, MoveArmC7, MoveArmQ, ReadArmC, ReadArmQ
from dexter_model import RobotModel
from dexter_model.kernel import FusedKernel
from dexter_model.pose import pose_to_transform

from .core import DriverCore
from .loop import Pacer
from .motion import TERMINAL_STATES, MotionBook
from .move_action import MoveArmServer
from .parameters import driver_parameters
from .read_server import NODE_NAME as READ_SERVER_NODE
from .readings import fill_read_arm_c, fill_read_arm_q
from . import state_share
from .urdf import build_urdf
from .validation import check_cartesian_goal, check_joint_goal

#: Wall seconds between publications of a request that no one has answered yet.
RESEND_INTERVAL_S = 0.4

RELIABLE = QoSProfile(depth=10, reliability=ReliabilityPolicy.RELIABLE, history=HistoryPolicy.KEEP_LAST)


class DriverNode(Node):
    """ROS adapter around :class:`DriverCore`."""

    def __init__(self):
        super().__init__("dexter_driver", namespace="dexter")
        self.config_name = declare_config(self)
        self.model = RobotModel.from_yaml(self.config_name)
        p = declare_all(self, driver_parameters(self.model.config["driver"]))
        self.p = p
        self.fast = p["mode"] == "fast"
        self.core = DriverCore(self.model, control_rate_hz=p["control_rate_hz"], command_timeout=p["command_timeout"],
                               payload=p["payload"], gravity_compensation=p["gravity_compensation"], gui=p["gui"])
        self.declare_parameter("robot_description", build_urdf(self.model, payload=p["payload"]))
        self.decimation = max(1, int(round(p["control_rate_hz"] / p["state_rate_hz"])))
        # Realtime stamps look like wall time; fast-mode stamps are sim time from 0 (published on /clock).
        self.epoch_ns = 0 if self.fast else time.time_ns()
        self.book = MotionBook()
        self.kinematics = FusedKernel(self.model)  # the state publisher's FK, a few us per call

        self.joint_state_pub = self.create_publisher(JointState, "joint_states", 10)
        self.ee_pose_pub = self.create_publisher(PoseStamped, "ee_pose", 10)
        self.request_pub = self.create_publisher(MotionRequest, "motion_request", RELIABLE)
        self.diagnostics_pub = self.create_publisher(DiagnosticArray, "/diagnostics", 10)
        self.clock_pub = self.create_publisher(Clock, "/clock", 10) if self.fast else None
        # The move services await the motion's end: every callback shares a reentrant group so that
        # statuses and commands are still handled while a move is awaited (one executor thread).
        group = ReentrantCallbackGroup()
        self.create_subscription(MotionStatus, "motion_status", self._on_status, RELIABLE, callback_group=group)
        self._share = None
        self._read_process = None
        self.read_server_restarts = 0
        if p["read_server"] == "process" and state_share.supported():
            self._share = state_share.StateWriter(self.model.n)
            first = self.core.measurement()
            self._share.write(first.time, first.position)
            self._start_read_server()
        else:
            if p["read_server"] == "process":
                self.get_logger().warning("no os.memfd_create on this platform: read services served by this node")
            self.create_service(ReadArmQ, "read_arm_q", self._read_arm_q, callback_group=group)
            self.create_service(ReadArmC, "read_arm_c", self._read_arm_c, callback_group=group)
        self.create_service(MoveArmQ, "move_arm_q", self._move_arm_q, callback_group=group)
        self.create_service(MoveArmC, "move_arm_c", self._move_arm_c, callback_group=group)
        self.create_service(MoveArmC7, "move_arm_c7", self._move_arm_c7, callback_group=group)
        self.create_service(Trigger, "stop", self._stop, callback_group=group)
        self.move_action = MoveArmServer(self, self.model, self.book, callback_group=group, stop=self._stop,
                                         moves={"q": self._move_arm_q, "c": self._move_arm_c, "c7": self._move_arm_c7},
                                         measurement=self.core.measurement)
        self.create_timer(0.02, self._check_deadlines, callback_group=group)
        self.create_timer(1.0, self._publish_diagnostics, callback_group=group)

        self._state_msg = JointState(name=list(self.model.joint_names))
        self._pose_msg = PoseStamped()
        self._pose_msg.header.frame_id = "base_link"
        # joint_command is taken by the servo loop thread itself, from a node of its own that no executor
        # spins: no hand-over between threads from a state to the command answering it. The loop waits
        # for a command on a wait set of that one subscription, built once.
        self._servo_node = rclpy.create_node("dexter_driver_servo", namespace=self.get_namespace(),
                                             context=self.context)
        self._command_sub = self._servo_node.create_subscription(JointCommand, "joint_command", self._on_command,
                                                                 RELIABLE)
        self._command_wait_set = rclpy_implementation.WaitSet(1, 0, 0, 0, 0, 0, self.context.handle)
        self._last_command_ns = -1
        self._running = True
        self.loop_cpu_s = 0.0
        self._last_diag = (time.monotonic(), 0, 0.0)
        self.pacer = Pacer(self.core.period, fast=self.fast, idle_rtf=p["fast_idle_rtf"],
                           max_catch_up_steps=p["max_catch_up_steps"],
                           steps_per_wakeup=p["steps_per_wakeup"] or self.decimation)
        self._thread = threading.Thread(target=self._loop, name="servo-loop", daemon=True)
        self._thread.start()
        self.get_logger().info(
            f"Dexter driver up: mode {p['mode']}, {p['control_rate_hz']:.0f} Hz servo, "
            f"{p['state_rate_hz']:.0f} Hz state, payload {'on' if p['payload'] else 'off'}")

    # --- servo loop thread ---------------------------------------------------

    def _loop(self):
        try:
            self._run_loop()
        except Exception:  # noqa: BLE001 - a publish racing the shutdown is expected; anything else is not
            if self.context.ok():
                raise
        finally:
            if self._share is not None:
                self._share.mark_stopped()

    def _run_loop(self):
        core = self.core
        share = self._share
        cpu_started = time.thread_time()
        while self._running:
            self.pacer.pace(core.steps, busy=self._busy_or_closing, wait=self.book.wait_for_change)
            measurement = core.step()
            if share is not None:
                share.write(measurement.time, measurement.values[0])
            if (core.steps - 1) % self.decimation == 0:
                self._take_commands()
                self._publish_state(measurement)
                # CPU time of the loop thread: physics + PID + publishing, without the waits below.
                now = time.thread_time()
                self.loop_cpu_s += now - cpu_started
                if self.fast:
                    self._lockstep(measurement)
                cpu_started = time.thread_time()

    def _take_commands(self):
        """Apply every joint_command that arrived since the last look (a cheap take, no wait set)."""
        sub = self._command_sub
        while True:
            with sub.handle:
                taken = sub.handle.take_message(sub.msg_type, sub.raw)
            if taken is None:
                return
            self._on_command(taken[0])

    def _wait_for_command(self, timeout_s):
        """Block (GIL released) until a joint_command is ready to take or ``timeout_s`` wall s pass."""
        wait_set = self._command_wait_set
        with self._command_sub.handle, self.context.handle:
            wait_set.clear_entities()
            wait_set.add_subscription(self._command_sub.handle)
            wait_set.wait(int(timeout_s * 1e9))

    def _busy_or_closing(self):
        return self.book.busy() or not self._running

    def _lockstep(self, m):
        """Fast mode: wait for the planner's answer, then for the command answering state ``m``."""
        give_up = time.monotonic() + 2.0 * self.p["response_timeout"]
        while self._running and self.book.has_pending() and time.monotonic() < give_up:
            self.book.wait_for_change(0.01)
            self._take_commands()
        if not self.book.lockstep_active():
            return
        # The controller answers this state (the first one at or after the request when a motion starts).
        wanted = self.epoch_ns + m.stamp_ns
        deadline = time.monotonic() + self.p["lockstep_timeout"]
        while self._running and self._last_command_ns < wanted and self.book.lockstep_active():
            remaining = deadline - time.monotonic()
            if remaining <= 0.0:
                break
            self._wait_for_command(min(remaining, 0.01))
            self._take_commands()

    def _publish_state(self, m):
        if not self.context.ok():
            self._running = False  # shutting down: the publishers are gone
            return
        stamp = ns_to_stamp(self.epoch_ns + m.stamp_ns, self._state_msg.header.stamp)
        msg = self._state_msg
        position, velocity, effort = m.values
        msg.position = array.array("d", position)
        msg.velocity = array.array("d", velocity)
        msg.effort = array.array("d", effort)
        self.joint_state_pub.publish(msg)
        pose = self._pose_msg
        pose.header.stamp = stamp
        transform_to_pose_msg(self.kinematics.fk(position), pose.pose)
        self.ee_pose_pub.publish(pose)
        if self.clock_pub is not None:
            self.clock_pub.publish(Clock(clock=stamp))

    # --- subscriptions ----------------------------------------------------------

    def _on_command(self, msg):
        # Commands of the running motion are followed; motion id 0 is a direct servo command,
        # accepted only while no motion runs. Anything else is a stale command: ignored.
        if msg.motion_id == self.book.active_id():
            if msg.motion_id != 0:
                self.book.accept(msg.motion_id, "accepted by the controller (its first command arrived)")
            stamp_ns = stamp_to_ns(msg.stamp) - self.epoch_ns
            if msg.mode == JointCommand.MODE_HOLD:
                reason = self.core.hold(np.asarray(msg.position) if len(msg.position) == self.model.n else None)
            else:
                reason = self.core.command(stamp_ns * 1e-9, msg.sample_times, msg.position, msg.velocity,
                                           msg.effort, msg.motion_id)
            if reason:
                self.get_logger().warning(f"joint_command refused: {reason}", throttle_duration_sec=1.0)
                self.core.hold()
        self._last_command_ns = max(self._last_command_ns, stamp_to_ns(msg.stamp))

    def _on_status(self, msg):
        record = self.book.update(msg)
        if record is not None and msg.state in TERMINAL_STATES:
            if msg.state == MotionStatus.SUCCEEDED:
                self.core.finish()
            elif msg.state in (MotionStatus.ABORTED, MotionStatus.PREEMPTED):
                self.core.hold()

    # --- read services --------------------------------------------------------

    def _read_arm_q(self, request, response):
        m = self.core.measurement()
        return fill_read_arm_q(self.model, m.time, m.position, response)

    def _read_arm_c(self, request, response):
        m = self.core.measurement()
        return fill_read_arm_c(self.model, m.time, m.position, response)

    def _start_read_server(self):
        """Start the read-service process on the shared encoder reading (same namespace and config).

        Linux sends the helper its parent-death signal when the *thread* that started it ends; the
        entry point starts and restarts it from the main thread (construction, executor timers).
        """
        args = [sys.executable, "-m", "dexter_driver.read_server", "--state-fd", str(self._share.fd),
                "--parent-pid", str(os.getpid()), "--ros-args", "-r", f"__ns:={self.get_namespace()}",
                "-r", f"__node:={READ_SERVER_NODE}", "-p", f"config:={self.config_name}"]
        self._read_process = subprocess.Popen(args, pass_fds=(self._share.fd,), stdin=subprocess.DEVNULL)

    def _watch_read_server(self):
        """Restart the read-service process if it died while the driver runs."""
        process = self._read_process
        if process is None or process.poll() is None or not self._running:
            return
        self.read_server_restarts += 1
        self.get_logger().error(f"read server (pid {process.pid}) exited with code {process.returncode}; "
                                f"restarting it (restart {self.read_server_restarts})")
        self._start_read_server()

    def _stop_read_server(self):
        process, self._read_process = self._read_process, None
        if process is None:
            return
        if process.poll() is None:
            process.terminate()
            try:
                process.wait(2.0)
            except subprocess.TimeoutExpired:
                process.kill()
                process.wait(2.0)

    # --- move services ------------------------------------------------------------

    async def _move_arm_q(self, request, response):
        reason = check_joint_goal(self.model, request.q, request.velocity)
        goal = MotionRequest(type=MotionRequest.TYPE_JOINT)
        if not reason:
            goal.goal_position = self.model.from_user(request.q).tolist()
        return await self._move(goal, request, response, reason)

    async def _move_arm_c(self, request, response):
        reason = check_cartesian_goal(self.model, request.p, request.elbow, request.velocity)
        goal = MotionRequest(type=MotionRequest.TYPE_CARTESIAN)
        if not reason:
            self._fill_cartesian(goal, request)
        return await self._move(goal, request, response, reason)

    async def _move_arm_c7(self, request, response):
        reason = check_cartesian_goal(self.model, request.p, request.elbow, request.velocity, j0=request.j0)
        goal = MotionRequest(type=MotionRequest.TYPE_CARTESIAN_J0)
        if not reason:
            self._fill_cartesian(goal, request)
            goal.goal_j0 = float(np.radians(request.j0))
        return await self._move(goal, request, response, reason)

    @staticmethod
    def _fill_cartesian(goal, request):
        transform_to_pose_msg(pose_to_transform(request.p), goal.goal_pose)
        goal.goal_elbow = float(np.radians(request.elbow))

    def _missing_node(self):
        if self.count_subscribers("motion_request") == 0:
            return f"planner not running: nobody subscribes to {self.get_namespace()}/motion_request"
        if self.count_subscribers("planned_trajectory") == 0:
            return f"controller not running: nobody subscribes to {self.get_namespace()}/planned_trajectory"
        return ""

    async def _move(self, goal, request, response, reason):
        reason = reason or self._missing_node() or self.book.busy_reason()
        if reason:
            return self._answer(response, False, reason)
        m = self.core.measurement()
        goal.velocity = float(request.velocity)
        goal.start_position = m.position.tolist()
        record = self.book.open(goal.type, request.wait, time.monotonic() + self.p["response_timeout"],
                                self.core.stats.watchdog_trips)
        goal.motion_id = record.motion_id
        ns_to_stamp(self.epoch_ns + m.stamp_ns, goal.stamp)
        record.request, record.sent_at = goal, time.monotonic()
        self.request_pub.publish(goal)
        await record.accepted
        if not record.accepted.result():
            return self._answer(response, False, record.message)
        if request.wait:
            await record.finished
            return self._answer(response, record.state == MotionStatus.SUCCEEDED, record.message)
        return self._answer(response, True, f"motion {record.motion_id} accepted: {record.message}")

    def _answer(self, response, success, message):
        response.success = bool(success)
        response.message = message
        response.q = self.model.to_user(self.core.measurement().position).tolist()
        return response

    def _stop(self, request, response):
        self.core.stop()
        stopped = self.book.stop("stopped by the stop service; arm holding")
        if stopped is not None:
            cancel = MotionRequest(type=MotionRequest.TYPE_STOP, motion_id=stopped)
            self.request_pub.publish(cancel)
        response.success = True
        response.message = f"motion {stopped} stopped, holding" if stopped is not None else "no motion; holding"
        return response

    # --- timers -------------------------------------------------------------------

    def _check_deadlines(self):
        """Fail motions whose planner/controller went silent (wall-clock budget, documented)."""
        now = time.monotonic()
        again = self.book.resend_due(now, RESEND_INTERVAL_S)
        if again is not None:
            self.request_pub.publish(again)
        expired = self.book.expire(now, self.core.stats.watchdog_trips, self.p["response_timeout"])
        if expired:
            self.core.hold()

    def _publish_diagnostics(self):
        self._watch_read_server()
        now, steps, cpu = time.monotonic(), self.core.steps, self.loop_cpu_s
        last_wall, last_steps, last_cpu = self._last_diag
        self._last_diag = (now, steps, cpu)
        elapsed = max(now - last_wall, 1e-9)
        window = max(steps - last_steps, 1)
        stats = self.core.stats
        status = DiagnosticStatus(level=DiagnosticStatus.OK, name=f"{self.get_fully_qualified_name()}: servo loop",
                                  message=f"{self.p['mode']} mode", hardware_id="dexter-sim")
        if stats.watchdog_trips or self.pacer.overruns or self.read_server_restarts:
            status.level = DiagnosticStatus.WARN
        values = {
            "sim_time_s": f"{self.core.time:.3f}",
            "control_rate_hz": f"{self.core.rate:.1f}",
            "achieved_steps_per_wall_second": f"{(steps - last_steps) / elapsed:.1f}",
            "real_time_factor": f"{(steps - last_steps) * self.core.period / elapsed:.3f}",
            "loop_cpu_us_per_step": f"{1e6 * (cpu - last_cpu) / window:.1f}",
            "overruns": str(self.pacer.overruns),
            "skipped_periods": str(self.pacer.skipped),
            "watchdog_trips": str(stats.watchdog_trips),
            "refused_commands": str(stats.refused_commands),
            "last_refusal": stats.last_refusal,
            "read_server": (f"process {self._read_process.pid}" if self._read_process is not None else "node"),
            "read_server_restarts": str(self.read_server_restarts),
        }
        status.values = [KeyValue(key=k, value=v) for k, v in values.items()]
        array = DiagnosticArray(status=[status])
        array.header.stamp = self.get_clock().now().to_msg()
        self.diagnostics_pub.publish(array)

    def close(self):
        """Stop the loop thread and release the simulation."""
        self._running = False
        self.book.wake()
        self._thread.join(timeout=2.0)
        self.move_action.destroy()
        self._servo_node.destroy_node()
        self._stop_read_server()
        if self._share is not None:
            self._share.close()
        self.core.close()


def main(args=None):
    """Console entry point ``dexter_driver``."""
    # The servo loop shares the GIL with the executor: hand it over often so services answer fast.
    sys.setswitchinterval(0.0001)
    return run_node(DriverNode, args)


if __name__ == "__main__":
    sys.exit(main())
