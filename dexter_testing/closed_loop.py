"""The driver <-> controller closed loop without ROS, exactly as the nodes run it in fast-mode lockstep.

Every ``decimation``-th physics step (250 Hz controller over a 1 kHz servo by
default) the measurement of that step goes through ``Tracker.update`` and the
command goes to the driver core, which applies it from the next step on. This
is what ``dexter_driver`` (``_loop`` / ``_lockstep`` / ``_on_command``) and
``dexter_controller`` (``_on_state``) do over ROS in ``mode:=fast``.

Used by ``bench/bench_control.py`` and ``test/test_control.py``::

    from dexter_testing.closed_loop import make_setup, plan_joint, run_move
    setup = make_setup("pd_gravity")
    plan = plan_joint(setup, np.radians([90, 30, -40, 60, 10, 45, -30, 20]), 1.0)
    trace = run_move(setup, plan)

No ROS import anywhere in this module.
"""

from dataclasses import dataclass, field

import numpy as np

from dexter_control.dynamics import DynamicsModel
from dexter_control.tracking import Tracker
from dexter_driver.hardware.core import DriverCore
from dexter_model.motion_state import MotionState
from dexter_model import RobotModel
from dexter_planner.planning import PlannerSettings, plan_cartesian_move, plan_joint_move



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
    next_motion_id: int = 1

    def close(self):
        self.core.close()
        self.dynamics.close()


def make_setup(mode=None, payload=False, controller_knows_payload=None, model=None, transmission="cable",
               **tracker_overrides):
    """Driver core + tracker configured like the nodes' defaults.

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
    driver = model.config["driver"]
    core = DriverCore(model, control_rate_hz=float(driver["control_rate_hz"]),
                      command_timeout=float(driver["command_timeout_s"]), payload=payload,
                      transmission=transmission)
    dynamics = DynamicsModel(model, payload=knows)
    if mode is not None:  # None: the configured mode (an override of None would be refused)
        tracker_overrides["mode"] = mode
    tracker = Tracker.from_config(model, dynamics, **tracker_overrides)
    decimation = max(1, int(round(core.rate * tracker.period)))
    return Setup(model, core, tracker, dynamics, tracker.mode, payload, knows, decimation,
                 PlannerSettings.from_config(model.config))


@dataclass
class MovePlan:
    """A planned motion as the controller receives it."""

    plan: object
    cartesian: bool
    j0_fixed: bool
    goal_T: np.ndarray        # 4x4 goal of the end effector, m
    goal_q: np.ndarray = None  # joint goal (joint moves), rad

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


def _apply(core, cmd):
    if cmd is None:
        return ""
    if cmd.hold:
        return core.hold(cmd.hold_position)
    m = core.measurement()
    return core.command(m.time, cmd.sample_times, cmd.position.ravel(), cmd.velocity.ravel(), cmd.effort.ravel())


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
    core, tracker, plan = setup.core, setup.tracker, move.plan
    motion_id = setup.next_motion_id
    setup.next_motion_id += 1
    refused0, trips0 = core.stats.refused_commands, core.stats.watchdog_trips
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
        m = core.step()  # measurement taken at the start of this step (time m.time, true state q_now)
        times.append(m.time)
        q_true.append(q_now)
        q_enc.append(m.values[0])
        if (core.steps - 1) % setup.decimation:
            continue
        cmd, st = tracker.update(m.time, m.position, m.velocity)
        if start_time is None:
            start_time = m.time
            t_limit = start_time + plan.duration + max_extra_s
        if cmd is not None and not cmd.hold:
            ref_t.append(m.time)
            ref_q.append(cmd.position[0].copy())
            ref_true.append(q_now)
            ref_enc.append(m.values[0])
        reason = _apply(core, cmd)
        if reason:
            core.hold()
            raise RuntimeError(f"driver refused the command at t = {m.time:.3f}: {reason}")
        if st is not None:
            status = st
            if st.state.terminal:
                end_time = m.time
                break
        if m.time > t_limit:
            core.hold()
            end_time = m.time
            break
    settle_t, settle_q, settle_enc = [], [], []
    for _ in range(int(round(settle_s * core.rate))):
        q_now = core.sim.state()[0]
        m = core.step()
        settle_t.append(m.time)
        settle_q.append(q_now)
        settle_enc.append(m.values[0])
    q_now = core.sim.state()[0]
    m = core.step()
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
    """The fast-mode loop on a bare core and tracker: a command every ``decimation`` steps, applied from
    the next step, until the motion ends; returns its final status.

    Raises
    ------
    AssertionError
        The core refused a command, or the motion did not end within ``max_steps`` steps.
    """
    for _ in range(max_steps):
        if core.steps % decimation == 0:
            m = core.measurement()
            command, status = tracker.update(m.time, m.position, m.velocity)
            if command is not None:
                if command.hold:
                    core.hold(command.hold_position)
                else:
                    reason = core.command(m.time, command.sample_times, command.position.ravel(),
                                          command.velocity.ravel(), command.effort.ravel())
                    assert reason is None, reason
            if status is not None and status.state.terminal:
                return status
        core.step()
    raise AssertionError("the motion did not end")

__all__ = ["Setup", "MovePlan", "Trace", "make_setup", "plan_joint", "plan_cartesian", "run_move", "run_tracker"]
