"""The driver <-> controller closed loop without ROS processes: the driver node's own servo cycle in
fast-mode lockstep, the controller's tracker answering every state.

Every physics step goes through :class:`dexter_driver.servo.servo_cycle.ServoCycle`, the
cycle ``dexter_driver`` runs (``servo_loop``): every ``decimation``-th step
publishes its state; the tracker answers it as ``dexter_controller`` does (its
command stamped with that state's stamp); the command goes through the
driver's command gate to the core, which applies it from the next step on; the
status goes to the motion book, which books the motion's end in the motion
lifecycle; and the cycle's lockstep checks that every state the driver would
wait for was answered. The driver's settings are the node's in ``mode:=fast``
(:class:`~dexter_driver.settings.DriverSettings` from the configuration:
``brake_after``, ``command_timeout``, ``max_command_jump_deg``, the decimation).

What it leaves out: DDS (each answer is handed over at once, in-process), the
planner node (plans are made here, from the measured position the driver's
request carries), the controller node's plausibility checks, the driver's
deadline timer and the wall clock: a state owed a command that did not come, or
a command the gate drops, is an error here, not a wait.

Used by ``bench/bench_control.py`` and ``test/test_control.py``::

    from dexter_testing.closed_loop import make_setup, plan_joint, run_move
    setup = make_setup("pd_gravity")
    plan = plan_joint(setup, np.radians([90, 30, -40, 60, 10, 45, -30, 20]), 1.0)
    trace = run_move(setup, plan)

No rclpy node, executor or context is made here (the messages are plain objects).
"""

import dataclasses
import math
from dataclasses import dataclass, field

import numpy as np

from builtin_interfaces.msg import Time

from dexter_common.conversions import ns_to_stamp
from dexter_common.drops import DropCounter
from dexter_control.dynamics import DynamicsModel
from dexter_control.messages import command_message
from dexter_control.tracking import Tracker
from dexter_driver.servo.command_gate import CommandGate
from dexter_driver.hardware.core import DriverCore
from dexter_driver.motions.motion import MotionBook
from dexter_driver.servo.servo_cycle import Lockstep, ServoCycle
from dexter_driver.settings import DriverSettings, Mode
from dexter_interfaces.msg import MotionRequest
from dexter_model import RobotModel
from dexter_model.motion_state import MotionState
from dexter_planner.planning import PlannerSettings, plan_cartesian_move, plan_joint_move


class _AnsweredAtOnce:
    """The lockstep's waits here: the tracker has answered each state before the driver looks, so nothing
    more comes. A wait only advances this clock (virtual seconds, never the wall clock)."""

    running = True

    def __init__(self):
        self._now = 0.0

    def now(self):
        return self._now

    def for_book(self, seconds):
        self._now += seconds

    for_command = for_book

    def take(self):
        """Nothing to take: every answer was handed to the gate already."""


class DriverLoop:
    """The driver's side of the harness: its motion book, command gate and servo cycle around one core.

    Parameters
    ----------
    core : DriverCore
    settings : dexter_driver.settings.DriverSettings
        The driver's settings (fast mode: the cycle's decimation and lockstep, the gate's jump limit).
    """

    def __init__(self, core, settings):
        self.core, self.settings = core, settings
        self.book = MotionBook(core.lifecycle)
        self.drops = DropCounter()
        self._dropped = []
        self.gate = CommandGate(core, self.book, 0, self.drops, settings.allow_direct_commands,
                                math.radians(settings.max_command_jump_deg), self._dropped.append)
        self.cycle = ServoCycle(core, self.book, self.gate, settings)
        self._waits = _AnsweredAtOnce()

    def open(self, motion_type):
        """Open a motion as the driver's ``MoveRunner.run`` does, its request stamped with the newest
        measurement (the controller starts it at the next state); returns its id."""
        m = self.core.measurement()
        record = self.book.open(motion_type, True, math.inf)
        record.request = MotionRequest(type=motion_type, motion_id=record.motion_id,
                                       start_position=m.position.tolist())
        ns_to_stamp(m.stamp_ns, record.request.stamp)
        return record.motion_id

    def step(self, tracker):
        """One control period. At a state, the tracker (while it tracks) answers it and the driver takes the
        answer: returns the measurement and ``(command, status)`` of the tracker, or None between states.

        Raises
        ------
        RuntimeError
            The gate dropped the command, or the state was owed a command that did not come.
        """
        m, state = self.cycle.step()
        if not state:
            return m, None
        stamp_ns = self.cycle.published(m)
        motion_id = self.book.active_id()
        command, status = tracker.update(stamp_ns * 1e-9, m.position, m.velocity) if tracker.active else (None, None)
        if command is not None:
            stamp = ns_to_stamp(stamp_ns, Time())
            if not self.gate.apply(command_message(command, motion_id, stamp)):
                self.core.hold()
                raise RuntimeError(f"driver dropped the command at t = {m.time:.3f}: {self._dropped[-1]}")
        if status is not None:
            self.book.update(dataclasses.replace(status, motion_id=motion_id))
        if self.cycle.lockstep(stamp_ns, self._waits) is Lockstep.TIMED_OUT:
            raise RuntimeError(f"no command answered the state at t = {m.time:.3f} of motion {motion_id}, which "
                               "the driver waits for")
        return m, (command, status)

    def halt(self, tracker):
        """End the running motion with a hold of the measured position (a safety stop), as the driver's stop
        ends it in the book and the controller on the stop request."""
        motion_id = self.book.active_id()
        self.core.hold(ends=motion_id)
        self.book.stop("safety stop of the closed-loop harness", motion_id)
        if tracker.active:
            tracker.stop(tracker.motion.motion_id)


@dataclass
class Setup:
    """One simulated arm with its controller (what one launch of the suite holds)."""

    model: object
    core: DriverCore
    tracker: Tracker
    dynamics: DynamicsModel
    mode: str
    payload: bool
    controller_knows_payload: bool
    decimation: int
    settings: PlannerSettings
    #: The driver's motion book, command gate and servo cycle around ``core``.
    driver: DriverLoop

    def close(self):
        self.core.close()
        self.dynamics.close()


def make_setup(mode=None, payload=False, controller_knows_payload=None, model=None, transmission="cable",
               **tracker_overrides):
    """Driver core + tracker configured like the nodes' defaults (the driver's in ``mode:=fast``).

    Parameters
    ----------
    mode : str, optional
        Controller mode (pd_gravity, computed_torque, pid_only); default: the configured one.
    payload : bool
        The simulated arm carries the configured payload.
    controller_knows_payload : bool, optional
        The controller's dynamics model includes the payload (default: same as ``payload``).
    model : RobotModel, optional
    transmission : str
        The driver core's transmission, ``cable`` (the Dexter, as the driver's default) or ``rigid``.
    **tracker_overrides
        Keywords of :meth:`dexter_control.tracking.Tracker.from_config` (e.g. ``tolerances``).
    """
    model = model or RobotModel.from_yaml("dexter")
    knows = payload if controller_knows_payload is None else bool(controller_knows_payload)
    settings = DriverSettings.from_config(model.config, mode=Mode.FAST.value, payload=payload,
                                          transmission=transmission)
    core = DriverCore(model, **settings.core_options())
    dynamics = DynamicsModel(model, payload=knows)
    if mode is not None:  # None: the configured mode (an override of None would be refused)
        tracker_overrides["mode"] = mode
    tracker = Tracker.from_config(model, dynamics, **tracker_overrides)
    if round(core.rate * tracker.period) != settings.decimation:
        raise ValueError(f"the controller's period {tracker.period} s is not the driver's state period "
                         f"{settings.decimation / core.rate} s: the lockstep answers every state")
    return Setup(model, core, tracker, dynamics, tracker.mode, payload, knows, settings.decimation,
                 PlannerSettings.from_config(model.config), DriverLoop(core, settings))


@dataclass
class MovePlan:
    """A planned motion as the controller receives it."""

    plan: object
    cartesian: bool
    j0_fixed: bool
    goal_T: np.ndarray        # 4x4 goal of the end effector, m
    goal_q: np.ndarray = None  # joint goal (joint moves), rad

    @property
    def request_type(self):
        """The driver's motion request type of this move."""
        if not self.cartesian:
            return MotionRequest.TYPE_JOINT
        return MotionRequest.TYPE_CARTESIAN_J0 if self.j0_fixed else MotionRequest.TYPE_CARTESIAN

    @property
    def success(self):
        return self.plan.success

    @property
    def reason(self):
        return self.plan.reason


def plan_joint(setup, q_goal, velocity):
    """``move_arm_q``: plan from the current measured position (what the driver sends the planner)."""
    q_start = setup.core.measurement().position
    plan = plan_joint_move(setup.model, q_start, q_goal, velocity, settings=setup.settings)
    return MovePlan(plan, False, False, setup.model.fk(q_goal), np.asarray(q_goal, dtype=float))


def plan_cartesian(setup, ik, T_goal, elbow_goal, velocity, j0_goal=None):
    """``move_arm_c`` (``j0_goal`` None) or ``move_arm_c7``, planned from the measured position."""
    q_start = setup.core.measurement().position
    plan = plan_cartesian_move(setup.model, ik, q_start, T_goal, elbow_goal, velocity, j0_goal=j0_goal,
                               settings=setup.settings)
    return MovePlan(plan, True, j0_goal is not None, np.asarray(T_goal, dtype=float))


@dataclass
class Trace:
    """What one closed-loop move measured (SI units, sim time).

    ``times`` / ``q_true`` hold every physics step from the start of the
    motion to its terminal status; ``ref_*`` the controller ticks (reference =
    the tracker's position reference for that instant, true = simulator
    state at that instant); ``settle_*`` the held arm after the terminal
    status. The ``*_encoder`` twins hold the encoder reading at the same
    instants: what the driver reports and its servo closes on (equal to the
    true state within an encoder count on the rigid arm; off it by the cables'
    give on the cable arm).
    """

    times: np.ndarray
    q_true: np.ndarray
    ref_times: np.ndarray
    ref_positions: np.ndarray
    ref_true: np.ndarray
    settle_times: np.ndarray
    settle_q_true: np.ndarray
    status: object
    planned_duration: float
    achieved_duration: float
    start_time: float
    goal_T: np.ndarray = None
    goal_q: np.ndarray = None
    refused_commands: int = 0
    watchdog_trips: int = 0
    extra: dict = field(default_factory=dict)
    q_encoder: np.ndarray = None
    ref_encoder: np.ndarray = None
    settle_q_encoder: np.ndarray = None

    @property
    def state_name(self):
        return self.status.state.name if self.status else "NONE"

    @property
    def succeeded(self):
        return self.status is not None and self.status.state == MotionState.SUCCEEDED

    @property
    def final_q_true(self):
        """True joint positions at the end of the settle period."""
        return self.settle_q_true[-1] if len(self.settle_q_true) else self.q_true[-1]

    @property
    def final_q_encoder(self):
        """Encoder joint positions (the driver's reading) at the end of the settle period."""
        return self.settle_q_encoder[-1] if len(self.settle_q_encoder) else self.q_encoder[-1]


def run_move(setup, move, settle_s=0.5, max_extra_s=None):
    """Run one planned move through the closed loop until a terminal status, then hold ``settle_s``.

    Parameters
    ----------
    setup : Setup
    move : MovePlan
        A successful plan (from :func:`plan_joint` / :func:`plan_cartesian`).
    settle_s : float
        Sim seconds to keep stepping the held arm after the terminal status.
    max_extra_s : float, optional
        Safety stop: sim seconds past the planned end (default goal_time + 1 s).

    Returns
    -------
    Trace
    """
    if not move.success:
        raise ValueError(f"cannot run a refused plan: {move.reason}")
    core, tracker, plan, driver = setup.core, setup.tracker, move.plan, setup.driver
    refused0, trips0 = core.stats.refused_commands, core.stats.watchdog_trips
    motion_id = driver.open(move.request_type)
    tracker.start(motion_id, move.cartesian, plan.times, plan.positions, plan.velocities, plan.accelerations,
                  j0_fixed=move.j0_fixed)
    if max_extra_s is None:
        max_extra_s = tracker.tolerances.goal_time + 1.0
    times, q_true, ref_t, ref_q, ref_true = [], [], [], [], []
    q_enc, ref_enc = [], []
    start_time = None
    status = None
    end_time = None
    t_limit = None
    while True:
        q_now = core.sim.state()[0]
        m, answer = driver.step(tracker)  # measurement taken at the start of this step (time m.time, true q_now)
        times.append(m.time)
        q_true.append(q_now)
        q_enc.append(m.values[0])
        if answer is None:
            continue
        cmd, st = answer
        if start_time is None:
            start_time = m.time
            t_limit = start_time + plan.duration + max_extra_s
        if cmd is not None and not cmd.hold:
            ref_t.append(m.time)
            ref_q.append(cmd.position[0].copy())
            ref_true.append(q_now)
            ref_enc.append(m.values[0])
        if st is not None:
            status = st
            if st.state.terminal:
                end_time = m.time
                break
        if m.time > t_limit:
            driver.halt(tracker)
            end_time = m.time
            break
    settle_t, settle_q, settle_enc = [], [], []
    for _ in range(int(round(settle_s * core.rate)) + 1):
        q_now = core.sim.state()[0]
        m, _ = driver.step(tracker)
        settle_t.append(m.time)
        settle_q.append(q_now)
        settle_enc.append(m.values[0])
    return Trace(np.array(times), np.array(q_true), np.array(ref_t), np.array(ref_q).reshape(-1, setup.model.n),
                 np.array(ref_true).reshape(-1, setup.model.n), np.array(settle_t), np.array(settle_q), status,
                 plan.duration, end_time - start_time, start_time, move.goal_T, move.goal_q,
                 core.stats.refused_commands - refused0, core.stats.watchdog_trips - trips0,
                 q_encoder=np.array(q_enc), ref_encoder=np.array(ref_enc).reshape(-1, setup.model.n),
                 settle_q_encoder=np.array(settle_enc))


def run_tracker(core, tracker, max_steps=20000, decimation=4):
    """The driver's fast-mode cycle (:class:`DriverLoop`) on a bare core, with a tracker already started on a
    followed trajectory: a state every ``decimation`` steps, each answered by the tracker, until the motion
    ends; returns its final status. The core keeps its own settings (brake, watchdog).

    Raises
    ------
    AssertionError
        The motion did not end within ``max_steps`` steps.
    RuntimeError
        The driver dropped a command, or a state owed a command went unanswered.
    """
    settings = DriverSettings.from_config(core.model.config, mode=Mode.FAST.value, control_rate_hz=core.rate,
                                          state_rate_hz=core.rate / decimation)
    driver = DriverLoop(core, settings)
    driver.open(MotionRequest.TYPE_TRAJECTORY)
    for _ in range(max_steps):
        _, answer = driver.step(tracker)
        if answer is not None and answer[1] is not None and answer[1].state.terminal:
            return answer[1]
    raise AssertionError("the motion did not end")


__all__ = ["Setup", "DriverLoop", "MovePlan", "Trace", "make_setup", "plan_joint", "plan_cartesian", "run_move",
           "run_tracker"]
