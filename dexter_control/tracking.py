"""Trajectory tracking without ROS: reference horizon, feed-forward, completion (JTC-style constraints).

The tracker runs once per joint-state sample. Its time base is the stamp of
those samples (simulated time), so nothing here depends on the wall clock.

Every motion is checked against per-joint tolerances in the form of
:class:`~dexter_model.trajectory_goal.ResolvedTolerances` (a positive value
is checked, 0 is not): the Dexter moves use the configured defaults
(:meth:`Tracker.default_tolerances`) and must hold the goal for
``settle_time``; a followed trajectory (FollowJointTrajectory goal) brings its
own, resolved by the JTC rule, and succeeds at the first state within its goal
tolerance at or after its end, as joint_trajectory_controller does.
"""

import math
from dataclasses import dataclass, field

import numpy as np

from dexter_model.motion_state import ErrorCode, MotionState
from dexter_model.trajectory import SampledTrajectory
from dexter_model.transmission_statics import StaticCompensation
from dexter_model.trajectory_goal import ResolvedTolerances

from .horizon import HorizonSampler
from .laws import OperationalSpaceCorrection, TaskKinematics, feedforward
from .settings import ControllerSettings
from .tolerances import Tolerances


@dataclass
class Command:
    """What the controller sends the driver for one state sample.

    ``hold`` set: hold ``hold_position`` (rad) or, when it is None, the measured position.
    Otherwise follow the horizon (offsets s, and (N, n) arrays rad, rad/s, N m).
    """

    sample_times: np.ndarray = None
    position: np.ndarray = None
    velocity: np.ndarray = None
    effort: np.ndarray = None
    hold: bool = False
    hold_position: np.ndarray = None


@dataclass
class Status:
    """Progress report of the current motion."""

    motion_id: int
    state: MotionState
    progress: float
    time_remaining: float
    tracking_error: np.ndarray
    max_tracking_error: float
    message: str = ""
    error_code: ErrorCode = ErrorCode.SUCCESSFUL
    #: The reference (rad, rad/s) and the measured state (rad, rad/s) it was compared with; None before tracking.
    desired_position: np.ndarray = None
    desired_velocity: np.ndarray = None
    actual_position: np.ndarray = None
    actual_velocity: np.ndarray = None


@dataclass
class _Motion:
    motion_id: int
    cartesian: bool
    free: np.ndarray
    trajectory: SampledTrajectory
    horizon: HorizonSampler
    limits: ResolvedTolerances
    settle_time: float
    status_period: float
    followed: bool
    start_time: float = None
    settled_since: float = None
    max_error: float = 0.0
    last_status: float = -math.inf
    errors: np.ndarray = field(default_factory=lambda: np.zeros(0))
    start_offset: np.ndarray = None  # compensation: estimated links at the start minus the plan's start, rad
    #: The path tolerances with inf for the unchecked joints (rad, rad/s): one comparison a state finds no violation.
    path_bounds: tuple = (np.inf, np.inf)
    desired: tuple = (None, None)
    actual: tuple = (None, None)


class Tracker:
    """Follows one planned trajectory at a time.

    Parameters
    ----------
    model : dexter_model.RobotModel
        Robot.
    dynamics : dexter_control.dynamics.DynamicsModel
        The controller's dynamics model (feed-forward).
    mode : str
        ``pd_gravity``, ``computed_torque`` or ``pid_only``.
    period : float
        Controller period, s (spacing of the horizon samples).
    horizon : int
        Samples per command (covers ``horizon * period`` s of stalls).
    tolerances : Tolerances
        Completion and abort criteria.
    cartesian_gain : float
        Velocity gain ``K`` of the operational-space correction, 1/s.
    cartesian_position_gain : float
        Position gain ``k_p`` of the correction (dimensionless); both 0 disable it.
    status_period : float
        Spacing of EXECUTING reports of the Dexter moves, s of sim time.
    feedback_period : float
        Spacing of EXECUTING reports of followed trajectories (the action's feedback), s of sim time.
    compensation : dexter_model.transmission_statics.StaticCompensation, optional
        Elasticity compensation: the tracker follows and checks the links estimated from the encoders
        (``compensation.links``) and commands the encoder references that rest the links on the
        trajectory (``compensation.encoder_reference``; the feed-forward stays that of the links). The
        plan starts at the encoder reading; the difference to the estimated links is blended away
        along the motion's duration, so the reference does not jump. None: encoder space throughout.
    """

    def __init__(self, model, dynamics, mode, period, horizon, tolerances, cartesian_gain, status_period=0.1,
                 cartesian_position_gain=0.0, compensation=None, feedback_period=0.02):
        self.model = model
        self.dynamics = dynamics
        self.mode = mode
        self.period = float(period)
        self.offsets = self.period * np.arange(int(horizon))
        self._weights = np.linspace(0.0, 1.0, max(int(horizon) - 1, 1))[:, None]  # _horizon_feedforward's
        self.tolerances = tolerances
        self.task = TaskKinematics(model)
        self.correction = (OperationalSpaceCorrection(self.task, cartesian_gain, cartesian_position_gain)
                           if cartesian_gain > 0 or cartesian_position_gain > 0 else None)
        self.status_period = float(status_period)
        self.compensation = compensation
        self.feedback_period = float(feedback_period)
        self.motion = None
        self._now = None

    @classmethod
    def from_settings(cls, model, dynamics, settings, tolerances=None):
        """The tracker of a controller with ``settings`` (a ControllerSettings).

        ``tolerances`` default to those of the configuration's ``controller`` section.
        """
        if tolerances is None:
            tolerances = Tolerances.from_config(model.config["controller"], model.joint_names)
        compensation = (StaticCompensation.from_config(model.config, dynamics.gravity)
                        if settings.elasticity_compensation else None)
        return cls(model, dynamics, settings.mode, settings.period, settings.horizon_samples, tolerances,
                   settings.cartesian_gain, settings.status_period, settings.cartesian_position_gain, compensation,
                   settings.feedback_period)

    @classmethod
    def from_config(cls, model, dynamics, config=None, tolerances=None, **overrides):
        """The tracker of a controller started on a configuration (default ``model.config``).

        The one place where the ``controller`` section becomes a :class:`Tracker` (node, closed loop,
        tests). ``overrides`` are settings of :class:`~dexter_control.settings.ControllerSettings` by
        name (the node's parameters; None keeps the configured value); ``tolerances`` replace those of
        the section.
        """
        config = model.config if config is None else config
        overrides = {name: value for name, value in overrides.items() if value is not None}
        if tolerances is None:
            tolerances = Tolerances.from_config(config["controller"], model.joint_names)
        return cls.from_settings(model, dynamics, ControllerSettings.from_config(config, **overrides), tolerances)

    @property
    def active(self):
        """True while a motion is being tracked."""
        return self.motion is not None

    def default_tolerances(self):
        """The configured tolerances as :class:`ResolvedTolerances` (no path velocity check, as JTC's default)."""
        tol = self.tolerances
        return ResolvedTolerances(tol.path.copy(), np.zeros(self.model.n), tol.goal.copy(),
                                  tol.stopped_velocity.copy(), tol.goal_time)

    def start(self, motion_id, cartesian, times, positions, velocities, accelerations, j0_fixed=False,
              tolerances=None, start_time=None):
        """Take a new trajectory; returns the status of a motion it preempts (or None) and the ACCEPTED status.

        ``tolerances`` (a ResolvedTolerances) makes it a followed trajectory: checked against them, no settle
        time, reported every ``feedback_period``. ``start_time`` (s of sim time) is when its time 0 falls;
        None: the first state it is updated with. Before it the reference is the first point, at rest.
        """
        preempted = None
        if self.motion is not None:
            preempted = self._status(MotionState.PREEMPTED, self.motion.errors, f"preempted by motion {motion_id}",
                                     ErrorCode.PREEMPTED_BY_NEWER)
        if len(times) == 1:
            times = np.array([0.0, 1e-3])
            positions = np.repeat(positions, 2, axis=0)
            velocities = np.zeros_like(positions)
            accelerations = np.zeros_like(positions)
        trajectory = SampledTrajectory(times, positions, velocities, accelerations)
        free = np.arange(1 if j0_fixed else 0, self.model.n)
        followed = tolerances is not None
        self.motion = _Motion(motion_id, cartesian, free, trajectory, HorizonSampler(trajectory),
                              tolerances if followed else self.default_tolerances(),
                              0.0 if followed else self.tolerances.settle_time,
                              self.feedback_period if followed else self.status_period, followed,
                              start_time=start_time, errors=np.zeros(self.model.n))
        limits = self.motion.limits
        self.motion.path_bounds = tuple(np.where(tolerance > 0.0, tolerance, np.inf)
                                        for tolerance in (limits.path_position, limits.path_velocity))
        return preempted, self._status(MotionState.ACCEPTED, self.motion.errors, f"trajectory of {trajectory.duration:.3f} s")

    def stop(self, motion_id):
        """End the motion (the driver has taken over with its own controlled stop); returns a status or None."""
        if self.motion is None or self.motion.motion_id != motion_id:
            return None
        status = self._status(MotionState.STOPPED, self.motion.errors, "stopped", ErrorCode.STOPPED_BY_REQUEST)
        self.motion = None
        return status

    def abandon(self):
        """Forget the motion without a status (its driver is gone)."""
        self.motion = None

    def _status(self, state, errors, message, error_code=ErrorCode.SUCCESSFUL):
        m = self.motion
        duration = m.trajectory.duration
        elapsed = 0.0 if m.start_time is None or self._now is None else self._now - m.start_time
        progress = 1.0 if state == MotionState.SUCCEEDED else min(max(elapsed / duration, 0.0), 1.0) if duration > 0 else 1.0
        return Status(m.motion_id, state, progress, max(duration - elapsed, 0.0), errors.copy(), m.max_error, message,
                      error_code, *m.desired, *m.actual)

    def update(self, t, q, qd):
        """One controller step at the state sample ``(t, q, qd)``.

        Returns
        -------
        tuple
            ``(Command or None, Status or None)``.
        """
        m = self.motion
        if m is None:
            return None, None
        self._now = t
        comp = self.compensation
        if comp is not None:
            q = comp.links(q)
        if m.start_time is None:
            m.start_time = t
            if comp is not None:
                m.start_offset = q - m.trajectory.q_start
        tau = t - m.start_time
        ts = tau + self.offsets
        Q, QD, QDD = m.horizon.sample(ts)
        if m.start_offset is not None:
            Q, QD = self._blend_start(m, ts, Q, QD)
        reference = Q[0].copy()
        if m.cartesian and self.correction is not None:
            offset, rate = self.correction.correct(reference, q, m.free)
            Q, QD = Q + offset, QD + rate
            reference = Q[0]
        errors = reference - q
        m.errors = errors
        m.max_error = max(m.max_error, float(np.abs(errors).max()))
        m.desired, m.actual = (reference.copy(), QD[0].copy()), (np.array(q, dtype=float), np.array(qd, dtype=float))
        velocity_errors = QD[0] - qd
        violation = ""
        if (np.abs(errors) > m.path_bounds[0]).any() or (np.abs(velocity_errors) > m.path_bounds[1]).any():
            violation = self._path_violation(m.limits, errors, velocity_errors)
        if violation:
            return self._end(MotionState.ABORTED, errors, f"path tolerance violated: {violation}; arm holding",
                             error_code=ErrorCode.PATH_TOLERANCE_VIOLATED)
        if tau >= m.trajectory.duration:
            inside, detail = self._goal_reached(m, Q[0], q, qd)
            if not inside:
                m.settled_since = None
            elif m.settled_since is None:
                m.settled_since = t
            if inside and t - m.settled_since >= m.settle_time - 1e-9:
                hold = Q[0].copy() if comp is None else comp.encoder_reference(Q[0])
                return self._end(MotionState.SUCCEEDED, errors, f"goal reached: {detail}", hold_position=hold)
            if tau > m.trajectory.duration + m.limits.goal_time:
                late = m.limits.goal_time
                text = (f"goal tolerance violated {late:.3f} s after the trajectory's end" if m.followed
                        else f"goal not reached {late:.1f} s after the planned end")
                if inside:
                    # Inside at this instant, but not for long enough: say so, or the error looks fine.
                    detail += (f"; inside the tolerance only for the last {t - m.settled_since:.3f} s "
                               f"of the {m.settle_time:.3f} s it must hold")
                return self._end(MotionState.ABORTED, errors, f"{text}: {detail}; arm holding",
                                 error_code=ErrorCode.GOAL_TOLERANCE_VIOLATED)
        effort = self._horizon_feedforward(Q, QD, QDD)
        if comp is not None:
            Q = np.array([comp.encoder_reference(row) for row in Q])
        command = Command(self.offsets.copy(), Q, QD, effort)
        status = None
        if t - m.last_status >= m.status_period - 1e-9:
            m.last_status = t
            status = self._status(MotionState.EXECUTING, errors, "executing")
        return command, status

    @staticmethod
    def _blend_start(m, ts, Q, QD):
        """Fade the start offset out linearly over the trajectory's duration (position and its rate)."""
        duration = m.trajectory.duration
        if duration <= 0.0:
            return Q, QD
        remaining = np.clip(1.0 - ts / duration, 0.0, 1.0)
        moving = (ts < duration).astype(float)
        return (Q + remaining[:, None] * m.start_offset,
                QD - moving[:, None] * (m.start_offset / duration))

    def _end(self, state, errors, message, hold_position=None, error_code=ErrorCode.SUCCESSFUL):
        """End the motion: a hold command (at ``hold_position``, default the measured one) and its final status."""
        status = self._status(state, errors, message, error_code)
        self.motion = None
        return Command(hold=True, hold_position=hold_position), status

    def _horizon_feedforward(self, Q, QD, QDD):
        """Feed-forward of the horizon: exact for the first two samples (the ones the driver uses
        until the next command) and the last; linear in between, which only matters during a stall."""
        count = Q.shape[0]
        if count <= 3:
            return feedforward(self.mode, self.dynamics, Q, QD, QDD)
        keys = [0, 1, count - 1]
        exact = feedforward(self.mode, self.dynamics, Q[keys], QD[keys], QDD[keys])
        effort = np.empty_like(Q)
        effort[0] = exact[0]
        effort[1:] = exact[1] + self._weights * (exact[2] - exact[1])
        return effort

    @staticmethod
    def _path_violation(limits, position_errors, velocity_errors):
        """The first path tolerance exceeded (joint, error and tolerance), or ""."""
        for errors, tolerance, unit in ((position_errors, limits.path_position, "deg"),
                                        (velocity_errors, limits.path_velocity, "deg/s")):
            over = (tolerance > 0.0) & (np.abs(errors) > tolerance)
            if np.any(over):
                j = int(np.argmax(over))
                kind = "tracking error" if unit == "deg" else "velocity error"
                return (f"J{j} {kind} {math.degrees(errors[j]):.4g} {unit} > "
                        f"{math.degrees(tolerance[j]):.4g} {unit}")
        return ""

    def _goal_reached(self, m, q_goal, q, qd):
        tol = self.tolerances
        limits = m.limits
        moving = (limits.goal_velocity > 0.0) & (np.abs(qd) > limits.goal_velocity)
        if m.cartesian:
            e = self.task.error(q_goal, q)
            position, orientation, elbow = np.linalg.norm(e[:3]), np.linalg.norm(e[3:6]), abs(e[6])
            detail = (f"pose error {1000 * position:.4f} mm, {math.degrees(orientation):.4f} deg, "
                      f"elbow {math.degrees(elbow):.4f} deg")
            inside = position <= tol.position and orientation <= tol.orientation and elbow <= tol.elbow
        else:
            error = np.abs(q_goal - q)
            checked = limits.goal_position > 0.0
            over = checked & (error > limits.goal_position)
            inside = not np.any(over)
            if not inside:
                j = int(np.argmax(np.where(checked, error / np.where(checked, limits.goal_position, 1.0), 0.0)))
                detail = (f"J{j} position error {math.degrees(error[j]):.4g} deg > "
                          f"{math.degrees(limits.goal_position[j]):.4g} deg")
            else:
                j = int(np.argmax(error))
                detail = f"largest joint error {math.degrees(error[j]):.5f} deg on J{j}"
        if np.any(moving):
            j = int(np.argmax(np.where(moving, np.abs(qd) - limits.goal_velocity, -np.inf)))
            detail += (f"; J{j} still moving at {math.degrees(qd[j]):.4g} deg/s > "
                       f"{math.degrees(limits.goal_velocity[j]):.4g} deg/s")
        return inside and not np.any(moving), detail
