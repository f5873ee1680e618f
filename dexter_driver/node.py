"""``dexter_driver``: the hardware node. Simulated Dexter, joint servos, Dexter services.

Threads: the servo loop (:mod:`dexter_driver.servo.servo_loop`) runs in its own
thread (physics + PID every control period, state publication at
``state_rate_hz`` of sim time); the executor thread serves the move
services, ``stop`` and the subscriptions. They share only the servo core
(lock-protected hand-over), the motion book and the motion lifecycle both
consult (:mod:`dexter_driver.hardware.lifecycle`, under the core's lock), so
service handling never blocks the loop.

``read_arm_q`` and ``read_arm_c`` are answered by a helper process
(:mod:`dexter_driver.reads.read_server`, supervised by
:mod:`dexter_driver.reads.read_supervisor`) from the encoder reading the loop
writes to shared memory every step: a read then never waits for the loop's
share of the GIL. ``read_server:=node`` serves them from this node instead.

Simulation control (``simulation_interfaces``: reset, pause, steps) is served by
:mod:`dexter_driver.sim_control.server`; the loop thread carries its resets and steps out, handed over
through :class:`~dexter_driver.sim_control.control.SimulationControl`.
"""

import math
import sys
import time

from diagnostic_msgs.msg import DiagnosticArray
from rclpy.callback_groups import ReentrantCallbackGroup
from rclpy.node import Node
from std_srvs.srv import Trigger

from dexter_common import topics
from dexter_common.drops import DropCounter
from dexter_common.parameters import declare_all, declare_config
from dexter_common.runner import ros_remap_rules, run_node
from dexter_interfaces.msg import MotionStatus
from dexter_interfaces.srv import MoveArmC, MoveArmC7, MoveArmQ, ReadArmC, ReadArmQ
from dexter_model import RobotModel
from dexter_model.urdf import build_urdf

from .hardware.core import DriverCore
from .motions.follow_trajectory import FollowTrajectoryServer
from .motions.motion import MotionBook
from .motions.move_action import MoveArmServer
from .motions.moves import MoveRunner, cartesian_goal, joint_goal
from .reads import state_share
from .reads.read_supervisor import ReadServerSupervisor
from .reads.readings import fill_read_arm_c, fill_read_arm_q
from .servo.command_gate import CommandGate
from .servo.diagnostics import LoopDiagnostics
from .servo.servo_loop import ServoLoop
from .servo.tf_publisher import TfPublisher, frame_prefix
from .settings import DriverSettings, ReadServerKind
from .sim_control.control import SimulationControl, initial_position
from .sim_control.server import SimControlServer

NODE_NAME = "dexter_driver"


class DriverNode(Node):
    """ROS adapter around :class:`~dexter_driver.hardware.core.DriverCore`.

    Parameters
    ----------
    remaps : sequence of str
        The ``--ros-args`` remapping rules the process was started with (passed on to the read server).
    """

    def __init__(self, remaps=()):
        super().__init__(NODE_NAME, namespace="dexter")
        self.config_name = declare_config(self)
        self.model = RobotModel.from_yaml(self.config_name)
        p = declare_all(self, DriverSettings, self.model.config)
        self.p = p
        self.core = DriverCore(self.model, **p.core_options())
        self.initial_q = initial_position(self.model, p.initial_q)
        if not (self.initial_q == self.model.home).all():
            self.core.reset(self.initial_q)
        urdf = build_urdf(self.model, payload=p.payload)
        self.declare_parameter("robot_description", urdf)
        # Realtime stamps look like wall time; fast-mode stamps are sim time from 0 (published on /clock).
        self.epoch_ns = 0 if p.fast else time.time_ns()
        self.book = MotionBook(self.core.lifecycle)
        self.drops = DropCounter()
        self.moves = MoveRunner(self, self.core, self.book, p.response_timeout, self.epoch_ns, self.drops)
        self.sim_control = SimulationControl(p.fast, p.max_sim_steps, wake_loop=self.book.wake)
        self.moves.paused = lambda: self.sim_control.paused
        self.diagnostics_pub = self.create_publisher(DiagnosticArray, topics.DIAGNOSTICS, topics.STREAM_DEPTH)
        self.diagnostics = LoopDiagnostics(f"{self.get_fully_qualified_name()}: servo loop", p.mode)
        # The move services await the motion's end: every callback shares a reentrant group so that
        # statuses and commands are still handled while a move is awaited (one executor thread).
        group = ReentrantCallbackGroup()
        self.create_subscription(MotionStatus, topics.MOTION_STATUS, self.moves.on_status, topics.STATUS,
                                 callback_group=group)
        self._share = None
        self.read_supervisor = None
        if p.read_server == ReadServerKind.PROCESS.value and state_share.supported():
            self._share = state_share.StateWriter(self.model.n)
            first = self.core.measurement()
            self._share.write(first.time, first.position)
            self.read_supervisor = ReadServerSupervisor(self._share, self.get_namespace(), self.config_name,
                                                        remaps, self.get_logger())
            self.read_supervisor.start()
            self.create_timer(1.0, self.read_supervisor.watch, callback_group=group)
        else:
            if p.read_server == ReadServerKind.PROCESS.value:
                self.get_logger().warning("no os.memfd_create on this platform: read services served by this node")
            self.create_service(ReadArmQ, topics.READ_ARM_Q, self._read_arm_q, qos_profile=topics.SERVICE_QOS,
                            callback_group=group)
            self.create_service(ReadArmC, topics.READ_ARM_C, self._read_arm_c, qos_profile=topics.SERVICE_QOS,
                            callback_group=group)
        self.create_service(MoveArmQ, topics.MOVE_ARM_Q, self._move_arm_q, qos_profile=topics.SERVICE_QOS,
                            callback_group=group)
        self.create_service(MoveArmC, topics.MOVE_ARM_C, self._move_arm_c, qos_profile=topics.SERVICE_QOS,
                            callback_group=group)
        self.create_service(MoveArmC7, topics.MOVE_ARM_C7, self._move_arm_c7, qos_profile=topics.SERVICE_QOS,
                            callback_group=group)
        self.create_service(Trigger, topics.STOP, self._stop, qos_profile=topics.SERVICE_QOS,
                            callback_group=group)
        self.move_action = MoveArmServer(self, self.model, self.core, self.moves, group)
        self.create_timer(0.02, self.moves.check_deadlines, callback_group=group)
        self.create_timer(1.0, self._publish_diagnostics, callback_group=group)
        self.follow_trajectory = FollowTrajectoryServer(self, self.model, self.core, self.moves,
                                                        math.radians(p.trajectory_start_tolerance_deg),
                                                        self.epoch_ns, group)
        mount = (p.mount_x_m, p.mount_y_m, float(self.model.config.get("mount_height_mm", 0.0)) / 1000.0,
                 math.radians(p.mount_yaw_deg))
        self.tf = TfPublisher(self, self.model, urdf, frame_prefix(p.frame_prefix, self.get_namespace()),
                              p.world_frame, mount, p.tf_decimation,
                              self.epoch_ns + self.core.measurement().stamp_ns)

        gate = CommandGate(self.core, self.book, self.epoch_ns, self.drops, p.allow_direct_commands,
                           math.radians(p.max_command_jump_deg),
                           lambda text: self.get_logger().warning(text, throttle_duration_sec=1.0))
        self.loop = ServoLoop(self, self.core, self.book, gate, p, self.epoch_ns, self.sim_control, self._share,
                              self.tf)
        self.sim_server = SimControlServer(self, self.sim_control, self.loop, self.moves, self.initial_q, group)
        self.loop.start()
        self.get_logger().info(
            f"Dexter driver up: mode {p.mode}, {p.control_rate_hz:.0f} Hz servo, "
            f"{p.state_rate_hz:.0f} Hz state, payload {'on' if p.payload else 'off'}")

    # --- read services (read_server:=node) ------------------------------------

    def _read_arm_q(self, request, response):
        m = self.core.measurement()
        return fill_read_arm_q(self.model, m.time, m.position, response)

    def _read_arm_c(self, request, response):
        m = self.core.measurement()
        return fill_read_arm_c(self.model, m.time, m.position, response)

    # --- move services ------------------------------------------------------------

    async def _move_arm_q(self, request, response):
        goal, reason = joint_goal(self.model, request.q, request.velocity)
        return self._answer(response, await self.moves.run(goal, request.velocity, request.wait, reason))

    async def _move_arm_c(self, request, response):
        goal, reason = cartesian_goal(self.model, request.p, request.elbow, request.velocity)
        return self._answer(response, await self.moves.run(goal, request.velocity, request.wait, reason))

    async def _move_arm_c7(self, request, response):
        goal, reason = cartesian_goal(self.model, request.p, request.elbow, request.velocity, j0_deg=request.j0)
        return self._answer(response, await self.moves.run(goal, request.velocity, request.wait, reason))

    def _answer(self, response, outcome):
        response.success = outcome.success
        response.message = outcome.message
        response.q = self.model.to_user(self.core.measurement().position).tolist()
        return response

    def _stop(self, request, response):
        stopped = self.moves.stop()
        response.success = True
        response.message = f"motion {stopped} stopped, holding" if stopped is not None else "no motion; holding"
        return response

    # --- diagnostics ----------------------------------------------------------------

    def _publish_diagnostics(self):
        stamp = self.get_clock().now().to_msg()
        self.diagnostics_pub.publish(self.diagnostics.report(self.core, self.loop, self.read_supervisor, stamp,
                                                             self.drops))

    def close(self):
        """Stop the loop thread and the read server, and release the simulation."""
        self.loop.close()
        self.move_action.destroy()
        self.sim_server.destroy()
        if self.read_supervisor is not None:
            self.read_supervisor.stop()
        if self._share is not None:
            self._share.close()
        self.core.close()


def main(args=None):
    """Console entry point ``dexter_driver``."""
    # The servo loop shares the GIL with the executor: hand it over often so services answer fast.
    sys.setswitchinterval(0.0001)
    argv = sys.argv if args is None else args
    remaps = ros_remap_rules(argv, NODE_NAME)
    return run_node(lambda: DriverNode(remaps), argv)


if __name__ == "__main__":
    sys.exit(main())
