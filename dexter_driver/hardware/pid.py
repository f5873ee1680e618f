"""Per-joint PID of seed 001, ``tau = Kp e + Ki int(e) + Kd de/dt``, vectorised over the joints.

Practical refinements, all standard for joint servos:

* **Derivative on measurement**, filtered: the D term is ``Kd (qd_ref - qd)``
  with ``qd`` the filtered encoder velocity and ``qd_ref`` the reference
  velocity of the command (0 for a bare position step), so a step in the
  reference gives no derivative kick.
* **Setpoint weighting of unpredicted jumps**: a reference jump that the
  reference velocity does not explain passes through the prefilter
  ``(b Kp s + Ki) / (Kp s + Ki)`` before the loop sees it, which gives
  exactly the step response of the classic 2-DOF PID ``Kp (b r - y)``
  without loading the integrator; a trajectory whose velocity reference is
  consistent is tracked with the full error (no ramp lag).
* **Anti-windup**: conditional integration (the integral stops growing while
  the output is saturated in the direction of the error) and a clamp of the
  integral torque.
* **Saturation** at the joint effort limits.
* **Integral boost at standstill** (optional, :class:`StandstillBoost`; the cable arm's
  servo): while a joint's encoder reading has not changed for a while and its error is
  more than the band, the integral runs ``1 + boost`` times as fast. A motor stuck
  by its Coulomb friction a few counts off its reference (after the small overshoot of a
  settling wrist) is freed only when the integral has crossed the friction band ``2 fc``,
  at the rate ``Ki |e|``: well over a second at the goal tolerance on the wrist. While
  the motor sticks the loop is open (nothing moves), so the faster integral cannot
  destabilise it; the first count of motion ends the boost.
"""

from dataclasses import dataclass

import numpy as np

from .servo_kernel import KERNEL, doubles


@dataclass(frozen=True)
class PidGains:
    """Per-joint gains, SI units (arrays of shape (n,)).

    Attributes
    ----------
    kp : numpy.ndarray
        Proportional gain, N m / rad.
    ki : numpy.ndarray
        Integral gain, N m / (rad s).
    kd : numpy.ndarray
        Derivative gain, N m s / rad.
    setpoint_weight : numpy.ndarray
        Fraction ``b`` in [0, 1] of an unpredicted reference jump seen at once by the P term.
    integral_limit : numpy.ndarray
        Bound on the integral torque ``|Ki int(e)|``, N m.
    effort_limit : numpy.ndarray
        Output saturation, N m.
    """

    kp: np.ndarray
    ki: np.ndarray
    kd: np.ndarray
    setpoint_weight: np.ndarray
    integral_limit: np.ndarray
    effort_limit: np.ndarray

    def scaled(self, factor):
        """Gains multiplied by ``factor`` per joint: the same closed-loop poles for ``factor`` times the inertia."""
        factor = np.asarray(factor, dtype=float)
        return PidGains(self.kp * factor, self.ki * factor, self.kd * factor, self.setpoint_weight,
                        self.integral_limit, self.effort_limit)

    @classmethod
    def from_config(cls, pid_config, joint_names, effort_limit):
        """Gains from the ``pid`` section of the configuration, keyed by joint name."""
        def column(key):
            try:
                return np.array([float(pid_config[name][key]) for name in joint_names])
            except KeyError as missing:
                raise KeyError(f"pid configuration lacks {missing} (needs {key} for every joint)") from None

        gains = cls(
            kp=column("kp_nm_per_rad"),
            ki=column("ki_nm_per_rad_s"),
            kd=column("kd_nm_s_per_rad"),
            setpoint_weight=column("setpoint_weight"),
            integral_limit=column("integral_limit_nm"),
            effort_limit=np.asarray(effort_limit, dtype=float),
        )
        for name, values in (("kp", gains.kp), ("ki", gains.ki), ("kd", gains.kd)):
            if np.any(values < 0) or not np.all(np.isfinite(values)):
                raise ValueError(f"pid {name} gains must be finite and >= 0, got {values}")
        if np.any((gains.setpoint_weight < 0) | (gains.setpoint_weight > 1)):
            raise ValueError(f"pid setpoint_weight must be in [0, 1], got {gains.setpoint_weight}")
        return gains


@dataclass(frozen=True)
class StandstillBoost:
    """Integral boost of joints at standstill (see the module).

    Attributes
    ----------
    boost : float
        Extra integration rate at standstill, times the normal one (>= 0; 0: none).
    after_steps : int
        Control periods the reading must stay unchanged before the boost (>= 1).
    band : float
        Error below which no boost is given, rad (>= 0).
    """

    boost: float = 0.0
    after_steps: int = 1
    band: float = 0.0

    @classmethod
    def from_config(cls, section, period):
        """The boost of a ``standstill_integral`` section (``boost``, ``after_s``, ``band_deg``), or none
        when ``section`` is None.

        Raises
        ------
        ValueError
            A missing key or a value out of its range, named with the range.
        """
        if section is None:
            return cls()
        try:
            boost, after_s, band_deg = (float(section[k]) for k in ("boost", "after_s", "band_deg"))
        except KeyError as missing:
            raise ValueError(f"standstill_integral lacks {missing} (needs boost, after_s and band_deg)") from None
        if not (np.isfinite(boost) and boost >= 0.0):
            raise ValueError(f"standstill_integral.boost must be finite and >= 0, got {boost}")
        if not (np.isfinite(after_s) and after_s >= period):
            raise ValueError(f"standstill_integral.after_s must be at least one control period ({period} s), "
                             f"got {after_s}")
        if not (np.isfinite(band_deg) and band_deg >= 0.0):
            raise ValueError(f"standstill_integral.band_deg must be finite and >= 0, got {band_deg}")
        return cls(boost, int(round(after_s / period)), float(np.radians(band_deg)))


class JointPid:
    """Discrete PID for all joints at a fixed period.

    The update runs on plain Python floats, joint by joint: for the eight
    values of one arm that is several times cheaper than numpy, whose cost per
    call dominates on such short vectors (the servo loop runs it 1000-3000
    times a second).

    Parameters
    ----------
    gains : PidGains
        Per-joint gains.
    period : float
        Control period, s.
    standstill : StandstillBoost, optional
        Integral boost at standstill (default: none).
    """

    def __init__(self, gains, period, standstill=None):
        self.gains = gains
        self.period = float(period)
        with np.errstate(divide="ignore"):
            integral_time = np.where(gains.ki > 0, gains.kp / np.where(gains.ki > 0, gains.ki, 1.0), np.inf)
        has_ki = gains.ki > 0
        safe_ki = np.where(has_ki, gains.ki, 1.0)
        n = gains.kp.size
        self.n = n
        self.standstill = standstill or StandstillBoost()
        # Per joint: (kp, ki, kd, jump decay, unweighted fraction 1 - b, effort limit, integral bound,
        # integration rate at standstill, error band of the boost). Unpredicted jumps fade into the P term
        # with the integral time Kp/Ki.
        self._constants = list(zip(
            gains.kp.tolist(), gains.ki.tolist(), gains.kd.tolist(),
            np.exp(-self.period / integral_time).tolist(), (1.0 - gains.setpoint_weight).tolist(),
            gains.effort_limit.tolist(), np.where(has_ki, gains.integral_limit / safe_ki, 0.0).tolist(),
            [1.0 + self.standstill.boost] * n, [self.standstill.band] * n,
        ))
        self._kernel_constants = doubles(self._constants)
        self._still_after = float(self.standstill.after_steps)
        self._inverse_ki = np.where(has_ki, 1.0 / safe_ki, 0.0)
        self._integral = [0.0] * n
        self._jump = [0.0] * n
        self._last_reference = None
        #: Per joint: control periods the reading has stayed unchanged, and the reading before.
        self._still = [0.0] * n
        self._last_position = [float("nan")] * n

    @property
    def integral(self):
        """Integral of the shaped error per joint, rad s (a copy)."""
        return np.array(self._integral)

    def reset(self, reference=None, integral_torque=None):
        """Clear the state; optionally preload the integral torque (N m), e.g. the holding torque."""
        self._jump = [0.0] * self.n
        self._last_reference = None if reference is None else [float(v) for v in reference]
        self._integral = [0.0] * self.n
        self._still = [0.0] * self.n
        self._last_position = [float("nan")] * self.n
        if integral_torque is not None:
            self.add_integral_torque(integral_torque)

    def set_integral_torque(self, torque):
        """Make the integral term exactly ``torque`` (N m), e.g. the holding torque where a stop ended."""
        self._integral = (np.asarray(torque, dtype=float) * self._inverse_ki).tolist()

    def add_integral_torque(self, torque):
        """Add ``torque`` (N m) to the integral term, e.g. a feed-forward being handed over (bumpless)."""
        added = np.asarray(torque, dtype=float) * self._inverse_ki
        self._integral = (np.asarray(self._integral) + added).tolist()

    def update(self, reference, reference_velocity, position, velocity, feedforward):
        """One control step.

        Parameters
        ----------
        reference, reference_velocity : sequence of float
            Commanded position (rad) and velocity (rad/s).
        position, velocity : sequence of float
            Measured position (rad) and filtered velocity (rad/s).
        feedforward : sequence of float
            Torque added before saturation, N m.

        Lists of floats are the fast path; numpy arrays work too.

        Returns
        -------
        list of float
            Saturated joint torque, N m.
        """
        period = self.period
        last = self._last_reference if self._last_reference is not None else reference
        integral, jump, still, last_position = self._integral, self._jump, self._still, self._last_position
        if KERNEL is not None:
            torque = KERNEL.pid_update(reference, reference_velocity, position, velocity, feedforward, last,
                                       integral, jump, still, last_position, self._kernel_constants, period,
                                       self._still_after)
            self._last_reference = list(reference)
            return torque
        still_after = self._still_after
        torque = []
        for j, (r, rv, y, v, ff, lr, i, jp, st, ly, (kp, ki, kd, decay, unweighted, limit, bound, boosted, band)) \
                in enumerate(zip(reference, reference_velocity, position, velocity, feedforward, last, integral,
                                 jump, still, last_position, self._constants)):
            jp = jp * decay + (r - lr - rv * period)
            jump[j] = jp
            # The shaped error feeds P and I alike: the prefilter form of setpoint weighting.
            error = r - unweighted * jp - y
            raw = kp * error + ki * i + kd * (rv - v) + ff
            tau = limit if raw > limit else (-limit if raw < -limit else raw)
            st = st + 1.0 if y == ly else 0.0
            still[j] = st
            last_position[j] = y
            # Conditional integration: do not wind up against the saturation.
            if tau == raw or raw * error <= 0.0:
                rate = boosted if st >= still_after and (error > band or error < -band) else 1.0
                i += rate * error * period
                integral[j] = bound if i > bound else (-bound if i < -bound else i)
            torque.append(float(tau))
        self._last_reference = list(reference)
        return torque
