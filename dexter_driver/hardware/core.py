"""The driver's servo loop without ROS: simulation, encoders, PID, reference, watchdog.

One call of :meth:`DriverCore.step` is one control period: read the
encoders, evaluate the reference at the current simulated time, run the PID,
apply the torque and advance the physics by exactly one period. Simulated
time is kept as an integer step count, so it never drifts.

Two transmissions (:class:`Transmission`), chosen once at construction:

- ``rigid``: the encoders read the link angles, the PID torques act on the
  links (an ideal arm);
- ``cable`` (the Dexter): elastic, coupled transmissions between motors and
  links (:mod:`.transmission`). The encoders read the motor angles, which the
  driver decouples, ``q_enc = C^-1 theta / k``; the PID closes on those, its
  joint torques become motor torques ``u = C^-T tau`` and the cables' torques
  drive PyBullet's links. At rest the cables carry ``u``, so the links feel
  ``C^T u = tau``: the holding torque and the feed-forward stay joint torques
  (gravity at the joint), exactly as on the rigid arm. The servo also makes up
  most of each motor's Coulomb friction (:mod:`.friction_compensation`), which
  would otherwise stall the wrist a few counts off its goal.

Either way a :class:`Measurement` holds what the real driver could know (the
encoder values) and, apart, the true link state of the simulation (ground
truth, which the real arm cannot measure).

How each motion ended (which of its commands the core still takes) is the
:class:`~.lifecycle.MotionLifecycle`'s; its lock is the core's hand-over lock.
"""

import numpy as np

from .encoder import Encoders
from .friction_compensation import MotorFrictionCompensation
from .lifecycle import MotionLifecycle, Refusal, RefusalKind
from .measurement import Measurement
from .pid import JointPid, PidGains, StandstillBoost
from .reference import Horizon, stop_ramp, validate_horizon
from .requests import Hold, RequestSlot, Stop, Track
from .rest import rest_on_cables
from .servo_kernel import decoupling
from .sim import ArmSimulation
from .transmission import Transmission, TransmissionModel, stop_taper_s


class DriverCore:
    """Simulated Dexter hardware with its joint servos.

    Parameters
    ----------
    model : dexter_model.RobotModel
        Robot model; its configuration holds the ``driver`` section.
    control_rate_hz : float
        Physics and PID rate, Hz (one physics step per control period).
    command_timeout : float
        Sim seconds past the last reference sample of a motion's newest command before the watchdog
        trips (the motion is over: its later commands are refused).
    brake_after : float, optional
        Sim seconds after the stamp of the newest command at which, no newer command having come, the
        reference brakes to a stop along its path (a controlled stop at the joints' acceleration limits,
        then a hold where it ends); a command arriving later takes over again. None: at the end of the
        command's horizon.
    payload : bool
        Simulate the configured payload at the end effector.
    gravity_compensation : bool
        Add the simulator's gravity torque to the PID output.
    gui : bool
        Open a PyBullet window.
    transmission : Transmission or str
        ``cable`` (the Dexter, default) or ``rigid`` (an ideal arm). The cable arm's servo uses the
        motor-side gains of ``transmission.pid`` (and ``transmission.payload_gain_scale``), the rigid
        arm those of ``driver.pid``.
    lifecycle : MotionLifecycle, optional
        How the motions ended, shared with the motion book (default: a record of the core's own).
    """

    def __init__(self, model, control_rate_hz=1000.0, command_timeout=0.02, payload=False,
                 gravity_compensation=False, gui=False, brake_after=None, transmission=Transmission.CABLE,
                 lifecycle=None):
        try:
            self.transmission = Transmission(transmission)
        except ValueError:
            raise ValueError(f"transmission must be one of {[t.value for t in Transmission]}, "
                             f"got {transmission!r}") from None
        driver = model.config["driver"]
        cable = self.transmission is Transmission.CABLE
        self.model = model
        self.n = model.n
        self.rate = float(control_rate_hz)
        self.period = 1.0 / self.rate
        self._integer_rate = int(self.rate) if self.rate.is_integer() else 0
        self.command_timeout = float(command_timeout)
        self.brake_after = None if brake_after is None else float(brake_after)
        self.gravity_compensation = bool(gravity_compensation)
        self.sim = ArmSimulation(model, self.period, payload=payload, gui=gui)
        enc = model.config["encoders"]
        self.encoders = Encoders(enc["resolution_counts_per_turn"], enc["reduction_ratio"], self.period,
                                 float(driver["velocity_filter_cutoff_hz"]))
        servo = model.config["transmission"] if cable else driver
        gains = PidGains.from_config(servo["pid"], model.joint_names, model.limits.effort)
        if payload:
            gains = gains.scaled(servo["payload_gain_scale"])
        # None on the rigid arm; the cable arm has the model of its transmissions.
        self.drive = TransmissionModel.from_config(model.config, self.period) if cable else None
        if cable:
            self._decouple = decoupling(self.drive.coupling)
            self.friction_compensation = MotorFrictionCompensation.from_config(
                servo["friction_compensation"], self.drive.params.reflected_coulomb, self.encoders.rad_per_count,
                self.drive.coupling)
        self.pid = JointPid(gains, self.period, StandstillBoost.from_config(servo.get("standstill_integral"),
                                                                            self.period))
        #: Seconds over which a stop's deceleration fades out (the cable modes; see stop_ramp).
        self.stop_taper = stop_taper_s(model.config, self.transmission)
        self._effort_limit = gains.effort_limit.tolist()
        self.lower, self.upper = model.limits.lower, model.limits.upper
        self.lifecycle = MotionLifecycle() if lifecycle is None else lifecycle
        self._slot = RequestSlot(self.lifecycle)
        #: Watchdog trips and refused commands (:meth:`statistics` reads them from another thread).
        self.stats = self._slot.stats
        self._lock = self._slot.lock
        self._steps = 0
        self._horizon = None
        self._hold = None
        self._last_effort = [0.0] * self.n
        self.watchdog_tripped = False
        # The newest command of a motion: when to brake without a newer one, when the watchdog trips.
        self._brake_at = None
        self._commanded_until = None
        #: The motion whose command the reference follows (or followed last); the planned ends looked at.
        self._command_motion = self._planned_ends_seen = 0
        self.braking = False
        self._zeros = [0.0] * self.n
        self.reset(model.home)

    def reset(self, q, settled=True):
        """Place the arm at rest with its encoders reading ``q`` (rad) and hold there (loop thread only).

        ``settled`` (cable arm): the links rest under gravity on the stretched cables; False: the links
        at ``q`` on unstretched cables, from where they sag once the servo runs (the rigid arm ignores it).
        """
        q = np.asarray(q, dtype=float)
        self._slot.take()
        self._forget_commands()
        self._last_effort = self._zeros
        self.watchdog_tripped = False
        self._command_motion, self._planned_ends_seen = 0, self.lifecycle.planned_ends
        if self.drive is None:
            self.sim.reset(q)
            self.encoders.reset(q)
            q_meas = self.encoders.position
        else:
            q_meas = rest_on_cables(self.drive, self.sim, self.encoders, q, settled)
        # Preload the integrator with the holding torque so the servo starts bumplessly.
        holding = self._holding_torque(q_meas)
        self.pid.reset(q_meas, integral_torque=holding)
        self._hold = q_meas.tolist()
        self._horizon = None
        self._measurement = Measurement(self.time, self.stamp_ns(), q_meas.tolist(), [0.0] * self.n,
                                        np.asarray(holding, dtype=float).tolist(), self.sim.link_state())

    def restart_time(self):
        """Simulated time starts again from 0 (loop thread only). A command or stop ramp, timed on the old time
        line, gives way to a hold of its reference at this step, as a hold command would (bumpless: the
        feed-forward goes into the integrators), so that the arm stays where it was going."""
        self._slot.take()
        m = self._measurement
        if self._horizon is not None:
            self._enter_hold(self._horizon.sample_lists(self.time)[0])
        self._forget_commands()
        self._steps = 0
        with self._lock:
            self._measurement = Measurement(0.0, 0, *m.values, m.truth)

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
        """Simulated time of a step count in integer nanoseconds (exact for integer rates)."""
        steps = self._steps if steps is None else steps
        if self._integer_rate:
            return (steps * 1_000_000_000) // self._integer_rate
        return int(round(steps * 1e9 / self.rate))

    # --- commands (any thread) ------------------------------------------------

    def command(self, stamp, sample_times, position, velocity, effort, motion_id=0):
        """Submit a reference horizon; returns None when accepted, else the :class:`~.lifecycle.Refusal`.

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
        motion_id = int(motion_id)
        times = float(stamp) + np.asarray(sample_times, dtype=float)
        position = np.asarray(position, dtype=float)
        velocity = np.asarray(velocity, dtype=float)
        effort = np.asarray(effort, dtype=float)
        reason = validate_horizon(times, position, velocity, effort, self.lower, self.upper,
                                  self.model.limits.effort)
        if reason:
            return self._slot.refuse(Refusal(RefusalKind.INVALID, reason))
        count = times.size
        horizon = Horizon(times, position.reshape(count, self.n), velocity.reshape(count, self.n),
                          effort.reshape(count, self.n), motion_id, stamp=float(stamp))
        return self._slot.put(Track(horizon), motion_id)

    def hold(self, position=None, motion_id=0, ends=0):
        """Hold ``position`` (rad, validated against the limits) or, by default, the measured position.

        ``motion_id``: the motion whose command this is (refused once that motion was ended by :meth:`stop`
        or another hold, or its watchdog tripped); ``ends``: the motion this hold ends (see :meth:`stop`).
        Returns None when accepted, else the :class:`~.lifecycle.Refusal`.
        """
        if position is not None:
            position = np.asarray(position, dtype=float)
            reason = validate_horizon(np.zeros(1), position, np.zeros(self.n), np.zeros(self.n), self.lower,
                                      self.upper, self.model.limits.effort)
            if reason:
                return Refusal(RefusalKind.INVALID, reason)
            position = tuple(position.tolist())
        return self._slot.put(Hold(position), int(motion_id), ends)

    def stop(self, ends=0):
        """Controlled stop: decelerate every joint at its acceleration limit, then hold.

        ``ends``: the motion this stop ends (0: none). Its commands still on their way are refused from
        now on: one checked against the motion book just before the stop must not take the arm over again.
        """
        self._slot.put(Stop(), ends=ends)

    def measurement(self):
        """The latest measurement (a consistent snapshot, safe from any thread)."""
        with self._lock:
            return self._measurement

    def statistics(self):
        """A copy of :attr:`stats` (a consistent snapshot, safe from any thread)."""
        return self._slot.statistics()

    @property
    def tracking(self):
        """True while a command horizon (not a hold) drives the reference."""
        return self._horizon is not None

    # --- servo loop (loop thread only) ---------------------------------------

    def _take_pending(self, q_meas):
        match self._slot.take():
            case None:
                return
            case Track(horizon):
                if self._horizon is None:
                    # Bumpless start: the feed-forward takes over the part of the holding torque it explains.
                    self.pid.add_integral_torque(-np.asarray(horizon.sample(self.time)[2]))
                self._horizon = horizon
                self.watchdog_tripped = False
                self.braking = False
                self._command_motion = horizon.motion_id
                self._commanded_until = horizon.end_time
                self._brake_at = horizon.end_time if self.brake_after is None else min(
                    horizon.stamp + self.brake_after, horizon.end_time)
                if self.lifecycle.ended_as_planned(horizon.motion_id):  # a command in flight at its motion's end
                    self._forget_commands()
            case Stop():
                self._forget_commands()
                m = self._measurement
                effort = self._last_effort if self._horizon is not None else self._zeros
                self._horizon = stop_ramp(self.time, np.array(q_meas), m.velocity, np.array(effort),
                                          self.model.limits.acceleration, self.lower, self.upper, 4.0 * self.period,
                                          taper=self.stop_taper)
            case Hold(position):
                self._enter_hold(q_meas if position is None else position)

    def _forget_commands(self):
        """No command stream is expected any more (a stop, a hold, a finished motion)."""
        self._brake_at = self._commanded_until = None
        self.braking = False

    def _brake(self, t):
        """Commands overdue: a controlled stop along the path from the reference at ``t``, the first step
        past ``_brake_at``. A command applied after its brake was due (it came late) stops from its
        reference one period past that, not from where it would have run on to by ``t``: the arm never
        goes further than the commanded path to then plus the braking distance."""
        position, velocity, effort = self._horizon.state_at(min(t, self._brake_at + self.period))
        self._horizon = stop_ramp(t, np.array(position), np.array(velocity), np.array(effort),
                                  self.model.limits.acceleration, self.lower, self.upper, 4.0 * self.period,
                                  dynamics=self.sim.inverse_dynamics, taper=self.stop_taper)
        self._brake_at = None
        self.braking = True
        return self._horizon

    def _holding_torque(self, q):
        """What the joint integrators hold at rest at ``q``: gravity, unless the driver adds it itself."""
        return np.zeros(self.n) if self.gravity_compensation else self.sim.gravity_torque(q)

    def _enter_hold(self, position, keep_watch=False, stopped=False):
        """Hold ``position``, carrying the last feed-forward torque into the integrator (bumpless).

        ``keep_watch``: the end of a controlled stop for lost commands; the watchdog still trips
        if no command comes, so that the motion ends as failed. ``stopped``: the end of a controlled
        stop; the integrators start from the holding torque at ``position`` instead, so that what they
        took up while braking (tracking transients) does not pull the arm back.
        """
        if not keep_watch:
            self._forget_commands()
        if stopped:
            self.pid.set_integral_torque(self._holding_torque(position))
            self._last_effort = self._zeros
        elif self._horizon is not None:
            self.pid.add_integral_torque(self._last_effort)
            self._last_effort = self._zeros
        self._horizon = None
        # A jump from the last reference to the hold position is shaped by the PID's setpoint weighting.
        self._hold = np.asarray(position, dtype=float).tolist()

    def step(self):
        """Run one control period; returns the measurement taken at its start.

        The values travel as lists of floats (on eight joints several times cheaper than numpy). The cable
        arm decouples its motor encoders, adds the motor friction compensation and drives the links through
        its transmissions (see the module); the rigid arm reads and torques the links directly.
        """
        t = self.time
        drive = self.drive
        q_true, qd_true = self.sim.link_state()
        if drive is None:
            q_meas, qd_meas = self.encoders.read(q_true)
        else:
            phi, phid = self.encoders.read(drive.phi)
            q_meas, qd_meas = self._decouple(phi), self._decouple(phid)
        reference, reference_velocity, feedforward = self._reference(t, q_meas)
        torque = self.pid.update(reference, reference_velocity, q_meas, qd_meas, feedforward)
        if drive is None:
            self.sim.step(torque)
        else:
            if self.friction_compensation.active:
                torque = self.friction_compensation.added_to(torque, reference, phi, self._effort_limit)
            self.sim.step(drive.step(torque, q_true, qd_true))
        measurement = Measurement(t, self.stamp_ns(), q_meas, qd_meas, torque, (q_true, qd_true))
        with self._lock:
            self._measurement = measurement
        self._steps += 1
        return measurement

    def _reference(self, t, q_meas):
        """Reference position, velocity and feed-forward (lists; rad, rad/s, N m) at ``t``, after the
        pending request, the end of a stop ramp, a brake for lost commands and the watchdog."""
        if self._slot.pending is not None:  # unlocked peek: a new command is at worst seen one step later
            self._take_pending(q_meas)
        if self._commanded_until is not None and not self.braking \
                and self._planned_ends_seen != self.lifecycle.planned_ends:  # unlocked peek, as above
            self._planned_ends_seen = self.lifecycle.planned_ends
            if self.lifecycle.ended_as_planned(self._command_motion):
                # No more commands due: the controller's final hold, applied at the step its stamp fixes, holds.
                self._forget_commands()
        horizon = self._horizon
        if horizon is not None:
            if horizon.hold_after:
                if t > horizon.end_time:
                    self._enter_hold(horizon.position[-1], keep_watch=self.braking, stopped=True)
                    horizon = None
            elif self._brake_at is not None and t > self._brake_at:
                horizon = self._brake(t)
        if self._commanded_until is not None and t > self._commanded_until + self.command_timeout:
            self._trip()
        if horizon is None:
            reference, reference_velocity, feedforward = self._hold, self._zeros, self._zeros
        else:
            reference, reference_velocity, feedforward = horizon.sample_lists(t)
            self._last_effort = feedforward
        if self.gravity_compensation:
            feedforward = [f + g for f, g in zip(feedforward, self.sim.gravity_torque(q_meas).tolist())]
        return reference, reference_velocity, feedforward

    def _trip(self):
        """The motion's command stream stopped: count it; the controlled stop runs on, then the arm holds."""
        self._slot.trip(self._command_motion)
        self.watchdog_tripped = True
        self._commanded_until = None

    def close(self):
        """Release the simulation."""
        self.sim.close()
