"""Joint reference for the servo loop: a held position or a timestamped command horizon.

The controller sends, at its own rate, the reference for the current instant
and the next few periods. The driver interpolates it at the control rate
(cubic Hermite on position and velocity, linear on the feed-forward torque),
so that a late command is ridden through; only when simulated time runs past
the last sample by more than ``command_timeout`` does the watchdog trip.
"""

from bisect import bisect_right
from dataclasses import dataclass, field

import numpy as np

from dexter_model.trajectory import hermite_point


@dataclass
class Horizon:
    """A validated command horizon in absolute simulated time.

    Attributes
    ----------
    times : numpy.ndarray
        Sample times, s of sim time, strictly increasing, shape (N,).
    position, velocity, effort : numpy.ndarray
        Shape (N, n): rad, rad/s, N m.
    motion_id : int
        Motion the command belongs to.
    hold_after : bool
        At the end, hold the last sample (a planned end, e.g. a stop ramp)
        instead of waiting for more commands until the watchdog trips.
    stamp : float
        Sim time (s) of the state the command answers (None for the driver's own ramps).
    """

    times: np.ndarray
    position: np.ndarray
    velocity: np.ndarray
    effort: np.ndarray
    motion_id: int = 0
    hold_after: bool = False
    stamp: float = None
    end_time: float = field(init=False)
    _samples: list = field(init=False, repr=False)
    _times: list = field(init=False, repr=False)

    def __post_init__(self):
        # Per sample (position, velocity, effort) as lists of floats: the servo step's fast path.
        self._samples = list(zip(self.position.tolist(), self.velocity.tolist(), self.effort.tolist()))
        self._times = self.times.tolist()
        self.end_time = self._times[-1]
        self._last = (self.position[-1].tolist(), [0.0] * self.position.shape[1], self.effort[-1].tolist())

    def sample_lists(self, t):
        """Reference at sim time ``t`` as three lists of floats (the servo loop's fast path).

        Cubic Hermite on position and velocity
        (:func:`dexter_model.trajectory.hermite_point`), linear on effort;
        before the first sample the first sample, after the last the last
        position at rest with the last effort.
        """
        times = self._times
        if t <= times[0]:
            return self._samples[0]
        if t >= times[-1]:
            return self._last
        k = bisect_right(times, t) - 1
        h = times[k + 1] - times[k]
        s = (t - times[k]) / h
        (p0, v0, e0), (p1, v1, e1) = self._samples[k], self._samples[k + 1]
        position, velocity = hermite_point(s, h, p0, v0, p1, v1)
        return position, velocity, [a + s * (b - a) for a, b in zip(e0, e1)]

    def state_at(self, t):
        """Reference at sim time ``t`` as three lists; past the last sample it runs on along the last
        sample's velocity (where a controlled stop starts from when the commands stop)."""
        if t <= self.end_time:
            return self.sample_lists(t)
        (p, v, e), late = self._samples[-1], t - self.end_time
        return [a + b * late for a, b in zip(p, v)], v, e

    def sample(self, t):
        """Reference (position, velocity, effort) at sim time ``t`` as arrays; clamped outside the horizon."""
        return tuple(np.array(values) for values in self.sample_lists(t))


def validate_horizon(times, position, velocity, effort, lower, upper, effort_limit):
    """Check a command horizon; returns an error message, or "" when it is acceptable.

    Parameters
    ----------
    times : numpy.ndarray
        Sample times, s, shape (N,).
    position, velocity, effort : numpy.ndarray
        Flat arrays of N x n values (rad, rad/s, N m), row-major.
    lower, upper : numpy.ndarray
        Joint position limits, rad.
    effort_limit : numpy.ndarray
        Joint torque limits, N m.
    """
    n = lower.size
    count = times.size
    if count == 0:
        return "command has no samples"
    for name, values in (("position", position), ("velocity", velocity), ("effort", effort)):
        if values.size != count * n:
            return f"command {name} has {values.size} values, expected {count} samples x {n} joints = {count * n}"
    for name, values in (("sample_times", times), ("position", position), ("velocity", velocity), ("effort", effort)):
        if not np.all(np.isfinite(values)):
            return f"command {name} contains a non-finite value"
    if count > 1 and np.any(np.diff(times) <= 0.0):
        return "command sample_times must be strictly increasing"
    q = position.reshape(count, n)
    outside = (q < lower) | (q > upper)
    if np.any(outside):
        k, j = np.argwhere(outside)[0]
        return (
            f"reference J{j} = {np.degrees(q[k, j]):.3f} deg (sample {k}) outside the joint limits "
            f"[{np.degrees(lower[j]):.1f}, {np.degrees(upper[j]):.1f}] deg"
        )
    tau = np.abs(effort.reshape(count, n))
    if np.any(tau > effort_limit):
        k, j = np.argwhere(tau > effort_limit)[0]
        return f"feed-forward J{j} = {tau[k, j]:.3f} N m (sample {k}) above the effort limit {effort_limit[j]:.1f} N m"
    return ""


def ramp_profile(tau, stop_time, taper):
    """Shape of a synchronised stop: the fraction of the start velocity still left and the distance run
    (in units of that velocity), at the offsets ``tau`` (s) from the start of braking.

    The deceleration is ``1 / stop_time`` of the start velocity per second (each joint's limit for the
    joint that needs longest), and over the last ``taper`` seconds it fades linearly to zero. A
    deceleration that ends abruptly is a step of acceleration, which sets an elastic transmission
    ringing; one faded over a period of the ringing leaves that mode (nearly) at rest. The fade costs
    a little distance: ``taper^2 / (24 stop_time)`` seconds of the start velocity, when ``stop_time`` is at
    least half the taper.

    Returns
    -------
    tuple
        ``(left, run, slowing, span)``: the fraction of the start velocity left and the distance run in
        units of it (s), each shaped as ``tau``; the deceleration as a fraction of the full one
        (shaped as ``tau``); and ``span``, the seconds the full deceleration would take to stop (the
        start velocity over ``span`` is the full deceleration).
    """
    tau = np.asarray(tau, dtype=float)
    if stop_time <= 0.0:
        return 0.0 * tau, 0.0 * tau, 0.0 * tau, 0.0
    taper = max(float(taper), 0.0)
    span = max(stop_time, 0.5 * taper)  # 1 / the deceleration: a stop shorter than the fade is slowed less
    full = span - 0.5 * taper  # seconds at the full deceleration, then the fade
    a = np.minimum(tau, full)
    left = 1.0 - a / span
    run = a - 0.5 * a * a / span
    slowing = np.where(tau < full, 1.0, 0.0)
    if taper > 0.0:
        u = np.clip(tau - full, 0.0, taper)
        left = left - (u - 0.5 * u * u / taper) / span
        run = run + (1.0 - full / span) * u - (0.5 * u * u - u ** 3 / (6.0 * taper)) / span
        slowing = np.where(tau < full, 1.0, 1.0 - u / taper)  # u stops at the taper: 0 once at rest
    return np.maximum(left, 0.0), run, slowing, span


def stop_duration(stop_time, taper):
    """Seconds a stop shaped by :func:`ramp_profile` lasts: ``stop_time`` plus half the taper (or
    the taper alone, when the stop is shorter than half of it)."""
    if stop_time <= 0.0:
        return 0.0
    taper = max(float(taper), 0.0)
    return max(stop_time, 0.5 * taper) + 0.5 * taper


def stop_ramp(t, position, velocity, effort, deceleration, lower, upper, dt, dynamics=None, taper=0.0):
    """Horizon that brings the arm to rest along its path, no joint decelerating faster than its limit.

    The joints are synchronised: with ``taper`` 0 all stop at the same instant
    ``T = max |v_j| / a_j``, joint ``j`` decelerating at ``|v_j| / T <= a_j``, so the
    reference moves along the direction of ``velocity`` (the tangent of the path it was
    on) instead of each joint stopping on its own. With a ``taper`` the deceleration fades
    to zero over its last ``taper`` seconds (:func:`ramp_profile`), which leaves an elastic
    transmission far less ringing after the stop.

    Parameters
    ----------
    t : float
        Sim time of the start, s.
    position, velocity, effort : numpy.ndarray
        State to brake from (rad, rad/s) and the feed-forward torque to keep (N m).
    deceleration : numpy.ndarray
        Per-joint deceleration limit, rad/s^2.
    lower, upper : numpy.ndarray
        Joint limits, rad; the ramp never leaves them.
    dt : float
        Sample spacing, s.
    dynamics : callable, optional
        ``dynamics(q, qd, qdd)``: inverse dynamics, N m. When given, the feed-forward of every sample
        is ``effort`` plus the change of the inverse dynamics from the start pose at rest: the
        braking torque and the velocity terms along the ramp, and the change of gravity. The joint integrators are then not loaded
        with the braking torque and do not pull the arm back once it has stopped.
    taper : float
        Seconds over which the deceleration fades out at the end (0: it ends at full deceleration).

    Returns
    -------
    Horizon
        Ends at rest with ``hold_after`` set.
    """
    velocity = np.asarray(velocity, dtype=float)
    stop_time = float(np.max(np.abs(velocity) / deceleration))
    duration = stop_duration(stop_time, taper)
    offsets = np.arange(0.0, duration + dt, dt)
    left, run, slowing, span = ramp_profile(offsets, stop_time, taper)
    q = np.clip(position + velocity * run[:, None], lower, upper)
    qd = velocity * left[:, None]
    efforts = np.tile(np.asarray(effort, dtype=float), (offsets.size, 1))
    if dynamics is not None and stop_time > 0.0:
        braking = -velocity / span
        at_rest = dynamics(position, velocity, 0.0 * velocity)
        for k, (qk, qdk, fraction) in enumerate(zip(q, qd, slowing)):
            efforts[k] += dynamics(qk, qdk, braking * fraction) - at_rest
    return Horizon(t + offsets, q, qd, efforts, hold_after=True)
