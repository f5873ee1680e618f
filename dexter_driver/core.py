"""The driver's servo loop without ROS: simulation, encoders, PID, reference, watchdog.

One call of :meth:`DriverCore.step` is one control period: read the
encoders, evaluate the reference at the current simulated time, run the PID,
apply the torque and advance the physics by exactly one period. Simulated
time is kept as an integer step count, so it never drifts.
"""

import threading
import time
from dataclasses import dataclass, field

import numpy as np

from .encoder import Encoders
from .pid import JointPid, PidGains
from .reference import Horizon, validate_horizon
from .sim import ArmSimulation


@dataclass
class Measurement:
    """What the driver reports: encoder values only (never the exact simulator state).

    Attributes
    ----------
    time : float
        Simulated time of the reading, s.
    stamp_ns : int
        The same time in integer nanoseconds.
    position, velocity, effort : numpy.ndarray
        rad, rad/s and applied torque N m, per joint.
    """

    time: float
    stamp_ns: int
    position: np.ndarray
    velocity: np.ndarray
    effort: np.ndarray


@dataclass
class LoopStatistics:
    """Diagnostics of the servo loop."""

    steps: int = 0
    overruns: int = 0
    skipped_steps: int = 0
    cpu_time_s: float = 0.0
    watchdog_trips: int = 0
    refused_commands: int = 0
    last_refusal: str = ""
    cpu_samples: list = field(default_factory=list)


class DriverCore:
    """Simulated Dexter hardware with its joint servos.

    Parameters
    ----------
    model : dexter_model.RobotModel
        Robot model; its configuration holds the ``driver`` section.
    control_rate_hz : float
        Physics and PID rate, Hz (one physics step per control period).
    command_timeout : float
        Sim seconds past the last reference sample before the watchdog holds.
    payload : bool
        Simulate the configured payload at the end effector.
    gravity_compensation : bool
        Add the simulator's gravity torque to the PID output.
    gui : bool
        Open a PyBullet window.
    """

    def __init__(self, model, control_rate_hz=1000.0, command_timeout=0.02, payload=False,
                 gravity_compensation=False, gui=False):
        driver = model.config["driver"]
        self.model = model
        self.n = model.n
        self.rate = float(control_rate_hz)
        self.period = 1.0 / self.rate
        self.command_timeout = float(command_timeout)
        self.gravity_compensation = bool(gravity_compensation)
        self.sim = ArmSimulation(model, self.period, payload=payload, gui=gui)
        enc = model.config["encoders"]
        self.encoders = Encoders(enc["resolution_counts_per_turn"], enc["reduction_ratio"], self.period,
                                 float(driver["velocity_filter_cutoff_hz"]))
        gains = PidGains.from_config(driver["pid"], model.joint_names, model.limits.effort)
        if payload:
            gains = gains.scaled(driver["payload_gain_scale"])
        self.pid = JointPid(gains, self.period)
        self.lower, self.upper = model.limits.lower, model.limits.upper
        self.stats = LoopStatistics()
        self._lock = threading.Lock()
        self._steps = 0
        self._pending = None
        self._horizon = None
        self._hold = None
        self._last_effort = np.zeros(self.n)
        self._motion_id = 0
        self.watchdog_tripped = False
        self._reset_to(model.home)

    def _reset_to(self, q):
        self.sim.reset(q)
        self.encoders.reset(q)
        q_meas = self.encoders.position
        # Preload the integrator with the holding torque so the servo starts bumplessly.
        holding = self.sim.gravity_torque(q_meas) if not self.gravity_compensation else np.zeros(self.n)
        self.pid.reset(q_meas, integral_torque=holding)
        self._hold = q_meas.copy()
        self._horizon = None
        self._measurement = Measurement(0.0, 0, q_meas.copy(), np.zeros(self.n), holding)

    # --- time -------------------------------------------------------------

    @property
    def steps(self):
        """Number of control periods simulated so far."""
        return self._steps

    @property
    def time(self):
        """Simulated time, s."""
        return self._steps / self.rate

    def stamp_ns(self, steps=None):
        """Simulated time of a step count in integer nanoseconds."""
        steps = self._steps if steps is None else steps
        return (steps * 1_000_000_000) // int(round(self.rate)) if float(self.rate).is_integer() else int(
            round(steps * 1e9 / self.rate))

    # --- commands (any thread) ------------------------------------------------

    def command(self, stamp, sample_times, position, velocity, effort, motion_id=0):
        """Submit a reference horizon; returns "" when accepted, else the reason for refusal.

        Parameters
        ----------
        stamp : float
            Sim time (s) the sample times are relative to.
        sample_times : array_like
            Offsets of the samples from ``stamp``, s.
        position, velocity, effort : array_like
            Flat N x n arrays (rad, rad/s, N m), row-major.
        motion_id : int
            Motion the command belongs to.
        """
        times = float(stamp) + np.asarray(sample_times, dtype=float)
        position = np.asarray(position, dtype=float)
        velocity = np.asarray(velocity, dtype=float)
        effort = np.asarray(effort, dtype=float)
        reason = validate_horizon(times, position, velocity, effort, self.lower, self.upper,
                                  self.model.limits.effort)
        if reason:
            with self._lock:
                self.stats.refused_commands += 1
                self.stats.last_refusal = reason
            return reason
        count = times.size
        horizon = Horizon(times, position.reshape(count, self.n), velocity.reshape(count, self.n),
                          effort.reshape(count, self.n), int(motion_id))
        with self._lock:
            self._pending = horizon
        return ""

    def hold(self, motion_id=0):
        """Hold the current measured position (stop, abort, or an explicit hold command)."""
        with self._lock:
            self._pending = "hold"
            self._motion_id = motion_id

    def measurement(self):
        """The latest measurement (a consistent snapshot, safe from any thread)."""
        with self._lock:
            return self._measurement

    @property
    def tracking(self):
        """True while a command horizon (not a hold) drives the reference."""
        return self._horizon is not None

    # --- servo loop (loop thread only) ---------------------------------------

    def _take_pending(self, q_meas):
        with self._lock:
            pending, self._pending = self._pending, None
        if pending is None:
            return
        if isinstance(pending, Horizon):
            self._horizon = pending
            self.watchdog_tripped = False
        else:
            self._enter_hold(q_meas)

    def _enter_hold(self, q_meas):
        """Hold where the arm is, carrying the last feed-forward into the integrator (bumpless)."""
        if self._horizon is not None and not self.gravity_compensation:
            ki = np.where(self.pid.gains.ki > 0, self.pid.gains.ki, 1.0)
            self.pid.integral += np.where(self.pid.gains.ki > 0, self._last_effort / ki, 0.0)
        self._horizon = None
        self._hold = q_meas.copy()
        self.pid.reset_jump(self._hold)

    def step(self):
        """Run one control period; returns the measurement taken at its start."""
        started = time.process_time()
        t = self.time
        q_true, _ = self.sim.state()
        q_meas, qd_meas = self.encoders.sample(q_true)
        self._take_pending(q_meas)
        horizon = self._horizon
        if horizon is not None and t > horizon.times[-1] + self.command_timeout:
            self.stats.watchdog_trips += 1
            self.watchdog_tripped = True
            self._enter_hold(q_meas)
            horizon = None
        if horizon is None:
            reference, reference_velocity, feedforward = self._hold, np.zeros(self.n), np.zeros(self.n)
        else:
            reference, reference_velocity, feedforward = horizon.sample(t)
            self._last_effort = feedforward
        if self.gravity_compensation:
            feedforward = feedforward + self.sim.gravity_torque(q_meas)
        torque = self.pid.update(reference, reference_velocity, q_meas, qd_meas, feedforward)
        self.sim.step(torque)
        measurement = Measurement(t, self.stamp_ns(), q_meas, qd_meas, torque)
        with self._lock:
            self._measurement = measurement
        self._steps += 1
        cpu = time.process_time() - started
        self.stats.steps += 1
        self.stats.cpu_time_s += cpu
        return measurement

    def close(self):
        """Release the simulation."""
        self.sim.close()
