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
"""

from dataclasses import dataclass

import numpy as np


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


class JointPid:
    """Discrete PID for all joints at a fixed period.

    Parameters
    ----------
    gains : PidGains
        Per-joint gains.
    period : float
        Control period, s.
    """

    def __init__(self, gains, period):
        self.gains = gains
        self.period = float(period)
        with np.errstate(divide="ignore"):
            integral_time = np.where(gains.ki > 0, gains.kp / np.where(gains.ki > 0, gains.ki, 1.0), np.inf)
        # Unpredicted jumps fade into the P term with the integral time Kp/Ki.
        self._jump_decay = np.exp(-self.period / integral_time)
        self._unweighted = 1.0 - gains.setpoint_weight
        n = gains.kp.size
        self.integral = np.zeros(n)
        self._jump = np.zeros(n)
        self._last_reference = None
        has_ki = gains.ki > 0
        safe_ki = np.where(has_ki, gains.ki, 1.0)
        # Precomputed per-joint constants keep the 1 kHz update to a few array operations.
        self._integral_bound = np.where(has_ki, gains.integral_limit / safe_ki, 0.0)
        self._safe_ki = safe_ki
        self._has_ki = has_ki
        self._low = -gains.effort_limit

    def reset(self, reference=None, integral_torque=None):
        """Clear the state; optionally preload the integral torque (N m), e.g. the holding torque."""
        self._jump[:] = 0.0
        self._last_reference = None if reference is None else np.array(reference, dtype=float)
        self.integral[:] = 0.0
        if integral_torque is not None:
            self.add_integral_torque(integral_torque)

    def add_integral_torque(self, torque):
        """Add ``torque`` (N m) to the integral term, e.g. a feed-forward being handed over (bumpless)."""
        self.integral += np.where(self._has_ki, np.asarray(torque, dtype=float) / self._safe_ki, 0.0)

    def update(self, reference, reference_velocity, position, velocity, feedforward):
        """One control step.

        Parameters
        ----------
        reference, reference_velocity : numpy.ndarray
            Commanded position (rad) and velocity (rad/s).
        position, velocity : numpy.ndarray
            Measured position (rad) and filtered velocity (rad/s).
        feedforward : numpy.ndarray
            Torque added before saturation, N m.

        Returns
        -------
        numpy.ndarray
            Saturated joint torque, N m.
        """
        g = self.gains
        last = self._last_reference if self._last_reference is not None else reference
        self._jump *= self._jump_decay
        self._jump += reference - last - reference_velocity * self.period
        self._last_reference = reference
        # The shaped error feeds P and I alike: the prefilter form of setpoint weighting.
        error = reference - self._unweighted * self._jump - position
        raw = g.kp * error + g.ki * self.integral + g.kd * (reference_velocity - velocity) + feedforward
        torque = np.minimum(np.maximum(raw, self._low), g.effort_limit)
        # Conditional integration: do not wind up against the saturation.
        winding = (raw != torque) & (raw * error > 0.0)
        self.integral += np.where(winding, 0.0, error * self.period)
        np.minimum(np.maximum(self.integral, -self._integral_bound), self._integral_bound, out=self.integral)
        return torque
