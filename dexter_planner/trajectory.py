"""Joint-space trajectory generators (pure numpy, no ROS).

Every trajectory is a :class:`Trajectory`: it has a ``duration`` in seconds and
is sampled with ``sample(t) -> (q, qd, qdd)`` or, vectorised,
``sample_many(ts) -> (Q, QD, QDD)``. Joint quantities are arrays of shape
``(n,)`` (``(m, n)`` when sampled at ``m`` times) in SI units: rad, rad/s,
rad/s^2 for revolute joints (the code itself is unit-agnostic).

Time is clamped: before ``t = 0`` a trajectory returns its start position at
rest, after ``duration`` its goal position at rest; inside ``[0, duration]``
(both ends included) it returns the profile itself.

Profiles (seed 000: quintic law and its minimum time; seed 004: trapezoid with
multi-joint synchronisation, cubic splines, kinematic scaling §7.4):

- :class:`Quintic` -- ``r(s) = 10 s^3 - 15 s^4 + 6 s^5``, C2, rest to rest.
- :class:`Trapezoidal` -- synchronised trapezoidal velocity, minimum time.
- :class:`Cubic` -- cubic point to point with given end velocities.
- :class:`CubicSpline` -- C2 cubic spline through via points.
- :class:`SampledTrajectory` -- cubic Hermite through samples (e.g. from IK).
- :class:`ScaledTrajectory` -- any trajectory slowed down by a factor ``k``.
"""

import abc
import math

import numpy as np

__all__ = [
    "QUINTIC_PEAK_VELOCITY",
    "QUINTIC_PEAK_ACCELERATION",
    "quintic_law",
    "quintic_min_time",
    "trapezoidal_timing",
    "scaled_limits",
    "time_scale_factor",
    "Trajectory",
    "Quintic",
    "Trapezoidal",
    "Cubic",
    "CubicSpline",
    "SampledTrajectory",
    "ScaledTrajectory",
]

#: max of dr/ds for the quintic law, reached at s = 1/2.
QUINTIC_PEAK_VELOCITY = 15.0 / 8.0
#: max of |d2r/ds2| for the quintic law, reached at s = 1/2 -+ sqrt(3)/6.
QUINTIC_PEAK_ACCELERATION = 10.0 / math.sqrt(3.0)


# --------------------------------------------------------------------------
# input validation
# --------------------------------------------------------------------------

def _vector(x, name, n=None, broadcast=False):
    """Return ``x`` as a finite float array of shape ``(n,)`` (a copy).

    A scalar is broadcast to ``(n,)`` when ``broadcast`` is true.
    """
    a = np.array(x, dtype=float)
    if broadcast and a.ndim == 0 and n is not None:
        a = np.full(n, float(a))
    if a.ndim != 1:
        raise ValueError(f"{name} must be a 1-D array, got shape {a.shape}")
    if a.shape[0] == 0:
        raise ValueError(f"{name} must not be empty")
    if n is not None and a.shape[0] != n:
        raise ValueError(f"{name} has {a.shape[0]} values, expected {n}")
    bad = np.flatnonzero(~np.isfinite(a))
    if bad.size:
        raise ValueError(f"{name}[{bad[0]}] is not finite ({a[bad[0]]})")
    return a


def _limits(x, name, n):
    """Return a positive, finite limit vector of shape ``(n,)``."""
    a = _vector(x, name, n, broadcast=True)
    bad = np.flatnonzero(a <= 0.0)
    if bad.size:
        raise ValueError(f"{name}[{bad[0]}] must be > 0, got {a[bad[0]]}")
    return a


def _positive_scalar(x, name, allow_zero=False):
    """Return ``x`` as a finite float that is > 0 (or >= 0)."""
    try:
        v = float(x)
    except (TypeError, ValueError):
        raise ValueError(f"{name} must be a number, got {x!r}") from None
    if not math.isfinite(v) or v < 0.0 or (v == 0.0 and not allow_zero):
        bound = ">= 0" if allow_zero else "> 0"
        raise ValueError(f"{name} must be finite and {bound}, got {v}")
    return v


def checked_duration(duration, minimum, limits="vmax/amax"):
    """``duration`` (s) validated against the minimum the limits allow; ``None`` gives the minimum.

    A relative slack of 1e-12 lets a computed minimum be passed back.
    """
    if duration is None:
        return minimum
    value = _positive_scalar(duration, "duration", allow_zero=True)
    if value < minimum * (1.0 - 1e-12):
        raise ValueError(f"duration {value:.6g} s is shorter than the minimum {minimum:.6g} s allowed by {limits}")
    return value


def _knot_times(times):
    """Validate strictly increasing knot times; return them shifted to 0."""
    t = _vector(times, "times")
    if t.shape[0] < 2:
        raise ValueError(f"times needs at least 2 values, got {t.shape[0]}")
    steps = np.diff(t)
    bad = np.flatnonzero(steps <= 0.0)
    if bad.size:
        i = bad[0]
        raise ValueError(
            f"times must be strictly increasing: times[{i + 1}] = {t[i + 1]} "
            f"<= times[{i}] = {t[i]}")
    return t - t[0]


def _matrix(x, name, shape):
    """Return a finite float array of exactly ``shape`` (a copy)."""
    a = np.array(x, dtype=float)
    if a.shape != shape:
        raise ValueError(f"{name} must have shape {shape}, got {a.shape}")
    if not np.all(np.isfinite(a)):
        raise ValueError(f"{name} contains non-finite values")
    return a


# --------------------------------------------------------------------------
# time laws and timing
# --------------------------------------------------------------------------

def quintic_law(tau):
    """Quintic time law ``r(tau) = 10 tau^3 - 15 tau^4 + 6 tau^5`` (seed 000).

    Parameters
    ----------
    tau : float or ndarray
        Normalised time ``t / T``; clamped to [0, 1], so that outside the
        motion the law is at rest (r' = r'' = 0 there).

    Returns
    -------
    r, dr, ddr : float or ndarray
        ``r`` in [0, 1] and its first and second derivatives with respect to
        ``tau`` (divide by ``T`` and ``T**2`` for time derivatives).
    """
    tau = np.clip(tau, 0.0, 1.0)
    one_minus = 1.0 - tau
    # factored forms: exact 0 and 1 at the ends, no cancellation there
    r = tau ** 3 * (10.0 - 15.0 * tau + 6.0 * tau * tau)
    dr = 30.0 * tau * tau * one_minus * one_minus
    ddr = 60.0 * tau * one_minus * (1.0 - 2.0 * tau)
    return r, dr, ddr


def quintic_min_time(delta, vmax, amax):
    """Minimum duration of a quintic move (seed 000).

    ``t_f = max_j max(15 |D_j| / (8 kv_j), sqrt(10 |D_j| / (sqrt(3) ka_j)))``:
    the quintic law peaks at ``15/8 D/T`` in velocity and ``10/sqrt(3) D/T^2``
    in acceleration, so this is the shortest ``T`` that keeps every joint
    within both of its limits.

    Parameters
    ----------
    delta : array_like, shape (n,)
        Joint displacements ``q1 - q0`` [rad].
    vmax, amax : array_like, shape (n,) or scalar
        Velocity [rad/s] and acceleration [rad/s^2] limits, > 0.

    Returns
    -------
    float
        Minimum duration [s]; 0 for a zero displacement.
    """
    d = np.abs(_vector(delta, "delta"))
    n = d.shape[0]
    v = _limits(vmax, "vmax", n)
    a = _limits(amax, "amax", n)
    t_vel = QUINTIC_PEAK_VELOCITY * d / v
    t_acc = np.sqrt(QUINTIC_PEAK_ACCELERATION * d / a)
    return float(np.max(np.maximum(t_vel, t_acc)))


def trapezoidal_timing(delta, vmax, amax):
    """Blend time and duration of the fastest synchronised trapezoid.

    All joints share the blend (acceleration) time ``ta`` and the duration
    ``T``; joint ``j`` then cruises at ``D_j / (T - ta)`` and accelerates at
    ``D_j / (ta (T - ta))`` (seed 004, synchronisation of more joints).

    Method: write ``c = T - ta`` (the instant the deceleration starts). The
    limits of every joint read ``c >= D_j / vmax_j`` and
    ``ta c >= D_j / amax_j``, and the profile needs ``ta <= c``. With
    ``c_min = max_j D_j / vmax_j`` and ``P = max_j D_j / amax_j`` the problem
    is: minimise ``T = ta + c`` subject to ``c >= c_min``, ``ta c >= P``,
    ``ta <= c``. At the optimum ``ta = P / c`` (a smaller ``ta`` breaks an
    acceleration limit, a larger one only adds time), and ``c + P / c`` grows
    with ``c`` for ``c >= sqrt(P)`` (which ``ta <= c`` imposes), hence::

        c = max(c_min, sqrt(P)),  ta = P / c,  T = c + ta

    ``c = sqrt(P)`` is the triangular case (no cruise). When every joint has
    the same ``vmax / amax`` ratio this is exactly seed 004's rule (the joint
    needing the most time sets ``ta`` and ``T``). When the ratios differ, the
    velocity bound and the acceleration bound may come from different joints,
    and the limiting joint's own ``(ta, T)`` could make another joint exceed
    its acceleration; the formula above is then the true minimum common ``T``
    for a shared ``ta`` (it can be longer than every single joint's own
    minimum time).

    Parameters
    ----------
    delta : array_like, shape (n,)
        Joint displacements [rad].
    vmax, amax : array_like, shape (n,) or scalar
        Velocity [rad/s] and acceleration [rad/s^2] limits, > 0.

    Returns
    -------
    ta, T : float
        Blend time and total duration [s]; both 0 for a zero displacement.
    """
    d = np.abs(_vector(delta, "delta"))
    n = d.shape[0]
    v = _limits(vmax, "vmax", n)
    a = _limits(amax, "amax", n)
    c_min = float(np.max(d / v))
    p = float(np.max(d / a))
    if p == 0.0:
        return 0.0, 0.0
    c = max(c_min, math.sqrt(p))
    ta = p / c
    return ta, c + ta


def scaled_limits(vmax, amax, ratio):
    """Limits for a move at a fraction ``ratio`` of full speed.

    The Dexter ``velocity`` argument is a ratio of the maximum velocity. A
    motion played ``1/ratio`` times slower has its velocities multiplied by
    ``ratio`` and its accelerations by ``ratio**2``; scaling the limits the
    same way keeps the shape of the minimum-time profile and only stretches
    its time axis (a ``ratio = 0.5`` move takes exactly twice as long as the
    full-speed one).

    Parameters
    ----------
    vmax, amax : array_like
        Full-speed velocity [rad/s] and acceleration [rad/s^2] limits.
    ratio : float
        Velocity ratio in (0, 1].

    Returns
    -------
    vmax_scaled, amax_scaled : ndarray
        ``vmax * ratio`` and ``amax * ratio**2``.
    """
    r = float(ratio)
    if not (math.isfinite(r) and 0.0 < r <= 1.0):
        raise ValueError(f"velocity ratio must be in (0, 1], got {ratio}")
    v = np.asarray(vmax, dtype=float)
    a = np.asarray(amax, dtype=float)
    return v * r, a * (r * r)


def time_scale_factor(qd, qdd, vmax, amax):
    """Smallest time stretch that brings a sampled trajectory within limits.

    Kinematic scaling (seed 004 §7.4): playing a trajectory ``k`` times slower
    divides velocities by ``k`` and accelerations by ``k**2``, so
    ``k = max(1, max|qd_j| / vmax_j, sqrt(max|qdd_j| / amax_j))``.

    Parameters
    ----------
    qd, qdd : array_like, shape (m, n) or (n,)
        Sampled velocities [rad/s] and accelerations [rad/s^2].
    vmax, amax : array_like, shape (n,) or scalar
        Limits, > 0.

    Returns
    -------
    float
        ``k >= 1``; use it with :class:`ScaledTrajectory`. Only as good as the
        sampling: peaks between samples are not seen.
    """
    qd = np.atleast_2d(np.asarray(qd, dtype=float))
    qdd = np.atleast_2d(np.asarray(qdd, dtype=float))
    if qd.shape != qdd.shape:
        raise ValueError(f"qd shape {qd.shape} differs from qdd shape {qdd.shape}")
    if not (np.all(np.isfinite(qd)) and np.all(np.isfinite(qdd))):
        raise ValueError("qd and qdd must be finite")
    n = qd.shape[1]
    v = _limits(vmax, "vmax", n)
    a = _limits(amax, "amax", n)
    if qd.shape[0] == 0:
        return 1.0
    k_vel = float(np.max(np.max(np.abs(qd), axis=0) / v))
    k_acc = math.sqrt(float(np.max(np.max(np.abs(qdd), axis=0) / a)))
    return max(1.0, k_vel, k_acc)


# --------------------------------------------------------------------------
# shared evaluation helpers
# --------------------------------------------------------------------------

def _hermite(u, h, qa, qb, va, vb):
    """Cubic Hermite segments evaluated at local times.

    Parameters
    ----------
    u, h : ndarray, shape (m,)
        Time since the segment start and segment duration [s].
    qa, qb, va, vb : ndarray, shape (m, n)
        End positions and end velocities of the segment of each sample.

    Returns
    -------
    q, qd, qdd : ndarray, shape (m, n)
    """
    u = u[:, None]
    h = h[:, None]
    d = qb - qa
    # seed 004, third-order polynomial: a2, a3 from the four end conditions
    c2 = (3.0 * d - (2.0 * va + vb) * h) / (h * h)
    c3 = ((va + vb) * h - 2.0 * d) / (h * h * h)
    q = qa + u * (va + u * (c2 + u * c3))
    qd = va + u * (2.0 * c2 + 3.0 * c3 * u)
    qdd = 2.0 * c2 + 6.0 * c3 * u
    return q, qd, qdd


def _segment_index(knots, ts):
    """Index of the knot interval holding each time (last one includes end)."""
    i = np.searchsorted(knots, ts, side="right") - 1
    return np.clip(i, 0, knots.shape[0] - 2)


def _solve_tridiagonal(sub, diag, sup, rhs):
    """Thomas algorithm for a tridiagonal system with several right sides.

    ``sub[0]`` and ``sup[-1]`` are ignored. No pivoting: meant for strictly
    diagonally dominant matrices (such as the spline matrix), for which the
    elimination is stable.

    Parameters
    ----------
    sub, diag, sup : ndarray, shape (N,)
        Sub-, main and super-diagonal.
    rhs : ndarray, shape (N, n)

    Returns
    -------
    ndarray, shape (N, n)
    """
    n_rows = diag.shape[0]
    c = np.zeros(n_rows)
    d = np.empty_like(rhs)
    c[0] = sup[0] / diag[0]
    d[0] = rhs[0] / diag[0]
    for i in range(1, n_rows):
        denom = diag[i] - sub[i] * c[i - 1]
        if i < n_rows - 1:
            c[i] = sup[i] / denom
        d[i] = (rhs[i] - sub[i] * d[i - 1]) / denom
    x = np.empty_like(rhs)
    x[-1] = d[-1]
    for i in range(n_rows - 2, -1, -1):
        x[i] = d[i] - c[i] * x[i + 1]
    return x


# --------------------------------------------------------------------------
# trajectories
# --------------------------------------------------------------------------

class Trajectory(abc.ABC):
    """Base class: a joint trajectory on ``[0, duration]``.

    Subclasses set ``duration`` [s], ``q_start`` and ``q_goal`` (shape (n,))
    and implement :meth:`_evaluate` for times inside ``[0, duration]``; the
    base class does the clamping and the scalar/vector plumbing.
    """

    duration: float
    q_start: np.ndarray
    q_goal: np.ndarray

    @property
    def n(self):
        """Number of joints."""
        return self.q_start.shape[0]

    @abc.abstractmethod
    def _evaluate(self, ts):
        """Profile at times ``ts`` (shape (m,), all in [0, duration]).

        Only called when ``duration > 0``. Returns ``(Q, QD, QDD)``, each of
        shape (m, n).
        """

    def _rest(self, q):
        z = np.zeros_like(q)
        return q.copy(), z, z.copy()

    def sample(self, t):
        """Position, velocity and acceleration at one time.

        Parameters
        ----------
        t : float
            Time since the start of the trajectory [s]; clamped (start at rest
            before 0, goal at rest after ``duration``).

        Returns
        -------
        q, qd, qdd : ndarray, shape (n,)
            [rad], [rad/s], [rad/s^2].
        """
        t = float(t)
        if not math.isfinite(t):
            raise ValueError(f"sample time must be finite, got {t}")
        if t < 0.0:
            return self._rest(self.q_start)
        if t > self.duration or self.duration == 0.0:
            return self._rest(self.q_goal)
        q, qd, qdd = self._evaluate(np.array([t]))
        return q[0], qd[0], qdd[0]

    def sample_many(self, ts):
        """Vectorised :meth:`sample`.

        Parameters
        ----------
        ts : array_like, shape (m,)
            Times [s], in any order; clamped like :meth:`sample`.

        Returns
        -------
        Q, QD, QDD : ndarray, shape (m, n)
        """
        ts = np.atleast_1d(np.asarray(ts, dtype=float))
        if ts.ndim != 1:
            raise ValueError(f"ts must be 1-D, got shape {ts.shape}")
        if not np.all(np.isfinite(ts)):
            raise ValueError("sample times must be finite")
        m, n = ts.shape[0], self.n
        Q = np.empty((m, n))
        QD = np.zeros((m, n))
        QDD = np.zeros((m, n))
        before = ts < 0.0
        after = ts >= 0.0 if self.duration == 0.0 else ts > self.duration
        inside = ~(before | after)
        Q[before] = self.q_start
        Q[after] = self.q_goal
        if np.any(inside):
            Q[inside], QD[inside], QDD[inside] = self._evaluate(ts[inside])
        return Q, QD, QDD


class Quintic(Trajectory):
    """Quintic rest-to-rest move shared by all joints (seed 000).

    ``q(t) = q0 + r(t / T) (q1 - q0)`` with ``r(s) = 10 s^3 - 15 s^4 + 6 s^5``:
    zero velocity and acceleration at both ends, continuous acceleration.

    Parameters
    ----------
    q0, q1 : array_like, shape (n,)
        Start and goal positions [rad].
    vmax, amax : array_like, shape (n,) or scalar
        Velocity [rad/s] and acceleration [rad/s^2] limits, > 0.
    duration : float, optional
        Duration [s]; defaults to :func:`quintic_min_time`. A duration
        shorter than that minimum raises ``ValueError``.

    Attributes
    ----------
    duration : float
        [s].
    min_duration : float
        Minimum duration allowed by the limits [s].
    """

    def __init__(self, q0, q1, vmax, amax, duration=None):
        self.q_start = _vector(q0, "q0")
        self.q_goal = _vector(q1, "q1", self.n)
        self.delta = self.q_goal - self.q_start
        self.min_duration = quintic_min_time(self.delta, vmax, amax)
        self.duration = checked_duration(duration, self.min_duration)

    def _evaluate(self, ts):
        T = self.duration
        r, dr, ddr = quintic_law(ts / T)
        q = self.q_start + np.outer(r, self.delta)
        return q, np.outer(dr / T, self.delta), np.outer(ddr / (T * T), self.delta)


class Trapezoidal(Trajectory):
    """Synchronised minimum-time trapezoidal velocity profile (seed 004).

    Each joint accelerates during its blend time ``ta_j``, cruises, and
    decelerates during the last ``ta_j`` of the common duration ``T``, at
    ``D_j / (T - ta_j)``; all joints start and finish together. Velocity is
    continuous and zero at both ends; acceleration is piecewise constant
    (``+a``, ``0``, ``-a``) and is not zero at ``t = 0`` or ``t = T``. A move
    too short to reach the velocity limit gets a triangular profile.

    Two synchronisations:

    - ``"phase"`` (default, seed 004): one blend time for all joints, from
      :func:`trapezoidal_timing` (the shortest common ``(ta, T)`` within every
      joint's limits). All joints are then proportional,
      ``q(t) = q0 + sigma(t) (q1 - q0)``: a straight line in joint space,
      like the quintic.
    - ``"time"``: ``T`` is the slowest joint's own minimum time and every
      other joint keeps its full acceleration with the blend time that makes
      it arrive at ``T`` (the smaller root of seed 004's
      ``a ta^2 - a T ta + D = 0``). Never longer than ``"phase"``, and as
      short as a per-joint time-synchronised planner (ruckig with infinite
      jerk), but the joint-space path is no longer a straight line. The two
      coincide when all joints have the same ``vmax / amax`` ratio.

    Parameters
    ----------
    q0, q1 : array_like, shape (n,)
        Start and goal positions [rad].
    vmax, amax : array_like, shape (n,) or scalar
        Velocity [rad/s] and acceleration [rad/s^2] limits, > 0.
    sync : {"phase", "time"}, optional
        Synchronisation, see above.

    Attributes
    ----------
    duration : float
        Duration [s].
    ta : ndarray, shape (n,)
        Blend time of each joint [s] (all equal for ``"phase"``).
    v_cruise, accel : ndarray, shape (n,)
        Signed cruise velocity [rad/s] and blend acceleration [rad/s^2].
    """

    def __init__(self, q0, q1, vmax, amax, sync="phase"):
        self.q_start = _vector(q0, "q0")
        n = self.n
        self.q_goal = _vector(q1, "q1", n)
        delta = self.q_goal - self.q_start
        if sync == "phase":
            ta, self.duration = trapezoidal_timing(delta, vmax, amax)
            self.ta = np.full(n, ta)
        elif sync == "time":
            self.duration, self.ta = self._time_sync(delta, vmax, amax)
        else:
            raise ValueError(f"sync must be 'phase' or 'time', got {sync!r}")
        self.sync = sync
        self.v_cruise = np.zeros(n)
        self.accel = np.zeros(n)
        moving = (delta != 0.0) & (self.ta > 0.0)
        # v and a from D, T, ta (not from the limits) so that the area under
        # the velocity is exactly D and q(T) == q1
        self.v_cruise[moving] = delta[moving] / (self.duration - self.ta[moving])
        self.accel[moving] = self.v_cruise[moving] / self.ta[moving]

    @staticmethod
    def _time_sync(delta, vmax, amax):
        n = delta.shape[0]
        vmax, amax = _limits(vmax, "vmax", n), _limits(amax, "amax", n)
        d = np.abs(delta)
        p = d / amax
        # each joint's own minimum time, then the slowest one sets T
        c = np.maximum(d / vmax, np.sqrt(p))
        own = np.where(d > 0.0, c + np.divide(p, c, out=np.zeros(n), where=c > 0), 0.0)
        T = float(np.max(own))
        if T == 0.0:
            return 0.0, np.zeros(n)
        # ta = (T - sqrt(T^2 - 4p)) / 2 written without cancellation; the
        # clamp absorbs rounding for the joint whose own triangle sets T
        root = np.sqrt(np.maximum(T * T - 4.0 * p, 0.0))
        return T, 2.0 * p / (T + root)

    def _evaluate(self, ts):
        T, ta = self.duration, self.ta
        t = ts[:, None]
        to_go = T - t
        accel = t < ta
        decel = t > T - ta
        a, v = self.accel, self.v_cruise
        # the goal-side phase is written from q1 so that q(T) == q1 exactly
        q = np.where(accel, self.q_start + 0.5 * a * t * t,
                     np.where(decel, self.q_goal - 0.5 * a * to_go * to_go,
                              self.q_start + v * (t - 0.5 * ta)))
        qd = np.where(accel, a * t, np.where(decel, a * to_go, v))
        qdd = np.where(accel, a, np.where(decel, -a, 0.0))
        return q, qd, qdd


class Cubic(Trajectory):
    """Cubic point-to-point move with given end velocities (seed 004).

    Parameters
    ----------
    q0, q1 : array_like, shape (n,)
        Start and goal positions [rad].
    duration : float
        Duration [s], > 0.
    v0, v1 : array_like, shape (n,) or scalar, optional
        Start and end velocities [rad/s]; default 0. Acceleration is not zero
        at the ends. The clamping outside ``[0, duration]`` still returns
        zero velocity, so with non-zero ``v0``/``v1`` do not sample outside.
    """

    def __init__(self, q0, q1, duration, v0=0.0, v1=0.0):
        self.q_start = _vector(q0, "q0")
        n = self.n
        self.q_goal = _vector(q1, "q1", n)
        self.duration = _positive_scalar(duration, "duration")
        self.v0 = _vector(v0, "v0", n, broadcast=True)
        self.v1 = _vector(v1, "v1", n, broadcast=True)

    def _evaluate(self, ts):
        m = ts.shape[0]
        rows = np.ones((m, 1))
        return _hermite(ts, np.full(m, self.duration), rows * self.q_start,
                        rows * self.q_goal, rows * self.v0, rows * self.v1)


class CubicSpline(Trajectory):
    """C2 cubic spline through via points with given end velocities.

    Seed 004 §7.2.2: each interval is a cubic; the knot velocities
    ``v_1 .. v_{k-2}`` solve the tridiagonal system (continuity of the
    acceleration at the inner knots, ``h_i = t_{i+1} - t_i``,
    ``d_i = q_{i+1} - q_i``)::

        h_i v_{i-1} + 2 (h_{i-1} + h_i) v_i + h_{i-1} v_{i+1}
            = 3 (h_i d_{i-1} / h_{i-1} + h_{i-1} d_i / h_i)

    with ``v_0`` and ``v_{k-1}`` given. The matrix is the same for all joints
    (§7.2.3), so one Thomas sweep solves every joint at once.

    Parameters
    ----------
    times : array_like, shape (k,)
        Strictly increasing knot times [s], k >= 2. The trajectory time is
        measured from ``times[0]`` (``sample(0)`` is ``points[0]``).
    points : array_like, shape (k, n)
        Via points [rad].
    v0, v1 : array_like, shape (n,) or scalar, optional
        Start and end velocities [rad/s]; default 0 (same caveat about
        clamping as :class:`Cubic`).

    Attributes
    ----------
    knots : ndarray, shape (k,)
        Knot times from 0 [s].
    velocities : ndarray, shape (k, n)
        Velocities at the knots [rad/s].
    """

    def __init__(self, times, points, v0=None, v1=None):
        self.knots = _knot_times(times)
        k = self.knots.shape[0]
        pts = np.array(points, dtype=float)
        if pts.ndim != 2 or pts.shape[0] != k or pts.shape[1] == 0:
            raise ValueError(f"points must have shape ({k}, n), got {pts.shape}")
        self.points = _matrix(pts, "points", pts.shape)
        n = pts.shape[1]
        self.q_start, self.q_goal = self.points[0].copy(), self.points[-1].copy()
        self.duration = float(self.knots[-1])
        v0 = _vector(0.0 if v0 is None else v0, "v0", n, broadcast=True)
        v1 = _vector(0.0 if v1 is None else v1, "v1", n, broadcast=True)
        self.velocities = self._knot_velocities(v0, v1)

    def _knot_velocities(self, v0, v1):
        h = np.diff(self.knots)
        d = np.diff(self.points, axis=0)
        vel = np.empty_like(self.points)
        vel[0], vel[-1] = v0, v1
        if h.shape[0] == 1:
            return vel
        # row r is the equation of inner knot i = r + 1
        h_prev, h_next = h[:-1], h[1:]
        rhs = 3.0 * (h_next[:, None] * d[:-1] / h_prev[:, None]
                     + h_prev[:, None] * d[1:] / h_next[:, None])
        rhs[0] -= h_next[0] * v0
        rhs[-1] -= h_prev[-1] * v1
        vel[1:-1] = _solve_tridiagonal(h_next, 2.0 * (h_prev + h_next), h_prev, rhs)
        return vel

    def _evaluate(self, ts):
        i = _segment_index(self.knots, ts)
        t0 = self.knots[i]
        return _hermite(ts - t0, self.knots[i + 1] - t0,
                        self.points[i], self.points[i + 1],
                        self.velocities[i], self.velocities[i + 1])


class SampledTrajectory(Trajectory):
    """Trajectory given by samples, e.g. IK solutions along a Cartesian path.

    Between samples, position and velocity come from the cubic Hermite
    interpolant of the sampled positions and velocities (C1, exact at the
    samples, velocity = derivative of position). Acceleration is the linear
    interpolation of the sampled accelerations when ``QDD`` is given: the
    Hermite second derivative jumps at every sample and is only first-order
    accurate, while the interpolated samples are continuous and second-order
    accurate, which suits a dynamics feed-forward better. Without ``QDD`` the
    Hermite second derivative is used (then fully consistent).

    Parameters
    ----------
    times : array_like, shape (k,)
        Strictly increasing sample times [s], k >= 2; trajectory time is
        measured from ``times[0]``.
    Q, QD : array_like, shape (k, n)
        Sampled positions [rad] and velocities [rad/s].
    QDD : array_like, shape (k, n), optional
        Sampled accelerations [rad/s^2].
    """

    def __init__(self, times, Q, QD, QDD=None):
        self.knots = _knot_times(times)
        k = self.knots.shape[0]
        Q = np.array(Q, dtype=float)
        if Q.ndim != 2 or Q.shape[0] != k or Q.shape[1] == 0:
            raise ValueError(f"Q must have shape ({k}, n), got {Q.shape}")
        self.Q = _matrix(Q, "Q", Q.shape)
        self.QD = _matrix(QD, "QD", Q.shape)
        self.QDD = None if QDD is None else _matrix(QDD, "QDD", Q.shape)
        self.q_start, self.q_goal = self.Q[0].copy(), self.Q[-1].copy()
        self.duration = float(self.knots[-1])

    def _evaluate(self, ts):
        i = _segment_index(self.knots, ts)
        t0 = self.knots[i]
        h = self.knots[i + 1] - t0
        u = ts - t0
        q, qd, qdd = _hermite(u, h, self.Q[i], self.Q[i + 1],
                              self.QD[i], self.QD[i + 1])
        if self.QDD is not None:
            w = (u / h)[:, None]
            qdd = (1.0 - w) * self.QDD[i] + w * self.QDD[i + 1]
        return q, qd, qdd


class ScaledTrajectory(Trajectory):
    """A trajectory played ``k`` times slower (seed 004 §7.4).

    ``q'(t) = q(t / k)``, so ``qd' = qd / k`` and ``qdd' = qdd / k**2`` and
    the duration becomes ``k * duration``. Pair with
    :func:`time_scale_factor`.

    Parameters
    ----------
    traj : Trajectory
        The trajectory to stretch.
    k : float
        Time-stretch factor, > 0 (``k > 1`` is slower).
    """

    def __init__(self, traj, k):
        if not isinstance(traj, Trajectory):
            raise ValueError(f"traj must be a Trajectory, got {type(traj).__name__}")
        self.traj = traj
        self.k = _positive_scalar(k, "k")
        self.q_start, self.q_goal = traj.q_start, traj.q_goal
        self.duration = traj.duration * self.k

    def _evaluate(self, ts):
        k = self.k
        # keep within the inner profile even if t / k rounds past its end
        inner_t = np.minimum(ts / k, self.traj.duration)
        q, qd, qdd = self.traj._evaluate(inner_t)
        return q, qd / k, qdd / (k * k)
