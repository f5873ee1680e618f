"""Sampled joint trajectories and their evaluation (pure numpy): the one cubic Hermite of the suite.

Shared by the planner (its generators build on :class:`Trajectory`), the
controller (it tracks a :class:`SampledTrajectory` received from the planner)
and the driver (it interpolates the controller's command horizon with
:func:`hermite_point`).

Every trajectory has a ``duration`` in seconds and is sampled with
``sample(t) -> (q, qd, qdd)`` or, vectorised, ``sample_many(ts) -> (Q, QD, QDD)``.
Joint quantities are arrays of shape ``(n,)`` (``(m, n)`` when sampled at
``m`` times) in SI units: rad, rad/s, rad/s^2 for revolute joints (the code
itself is unit-agnostic). Time is clamped: before ``t = 0`` a trajectory
returns its start position at rest, after ``duration`` its goal position at
rest; inside ``[0, duration]`` (both ends included) the profile itself.
"""

import abc
import math

import numpy as np

__all__ = [
    "as_vector",
    "as_limits",
    "as_matrix",
    "positive_scalar",
    "knot_times",
    "knots_and_rows",
    "hermite",
    "hermite_point",
    "segment_index",
    "Trajectory",
    "SampledTrajectory",
]


# --------------------------------------------------------------------------
# input validation
# --------------------------------------------------------------------------

def as_vector(x, name, n=None, broadcast=False):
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


def as_limits(x, name, n):
    """Return a positive, finite limit vector of shape ``(n,)``."""
    a = as_vector(x, name, n, broadcast=True)
    bad = np.flatnonzero(a <= 0.0)
    if bad.size:
        raise ValueError(f"{name}[{bad[0]}] must be > 0, got {a[bad[0]]}")
    return a


def positive_scalar(x, name, allow_zero=False):
    """Return ``x`` as a finite float that is > 0 (or >= 0)."""
    try:
        v = float(x)
    except (TypeError, ValueError):
        raise ValueError(f"{name} must be a number, got {x!r}") from None
    if not math.isfinite(v) or v < 0.0 or (v == 0.0 and not allow_zero):
        bound = ">= 0" if allow_zero else "> 0"
        raise ValueError(f"{name} must be finite and {bound}, got {v}")
    return v


def knot_times(times):
    """Validate strictly increasing knot times; return them shifted to 0."""
    t = as_vector(times, "times")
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


def knots_and_rows(times, rows, name):
    """Knot times shifted to 0 and a finite ``(k, n)`` array of one row per knot (copies), ``n >= 1``."""
    knots = knot_times(times)
    k = knots.shape[0]
    values = np.array(rows, dtype=float)
    if values.ndim != 2 or values.shape[0] != k or values.shape[1] == 0:
        raise ValueError(f"{name} must have shape ({k}, n), got {values.shape}")
    return knots, as_matrix(values, name, values.shape)


def as_matrix(x, name, shape):
    """Return a finite float array of exactly ``shape`` (a copy)."""
    a = np.array(x, dtype=float)
    if a.shape != shape:
        raise ValueError(f"{name} must have shape {shape}, got {a.shape}")
    if not np.all(np.isfinite(a)):
        raise ValueError(f"{name} contains non-finite values")
    return a


# --------------------------------------------------------------------------
# cubic Hermite
# --------------------------------------------------------------------------

def hermite(u, h, qa, qb, va, vb):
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


def segment_index(knots, ts):
    """Index of the knot interval holding each time (last one includes end)."""
    i = np.searchsorted(knots, ts, side="right") - 1
    return np.clip(i, 0, knots.shape[0] - 2)


def hermite_point(s, h, p0, v0, p1, v1):
    """Cubic Hermite of one segment at one instant, joint by joint on lists of floats.

    The same polynomial as :func:`hermite` in the normalised time ``s = u / h``;
    for the eight values of one arm at the servo rate, plain floats are several
    times cheaper than numpy.

    Parameters
    ----------
    s : float
        Normalised time in the segment, ``u / h`` in [0, 1].
    h : float
        Segment duration, s.
    p0, v0, p1, v1 : sequence of float
        Positions and velocities at the two ends of the segment.

    Returns
    -------
    tuple of list
        Position and velocity at ``s``.
    """
    s2 = s * s
    s3 = s2 * s
    # Basis on (p0, v0 h, p1, v1 h) and its derivative divided by h.
    h00, h10, h01, h11 = 2 * s3 - 3 * s2 + 1, (s3 - 2 * s2 + s) * h, 3 * s2 - 2 * s3, (s3 - s2) * h
    d00, d10, d01, d11 = (6 * s2 - 6 * s) / h, 3 * s2 - 4 * s + 1, (6 * s - 6 * s2) / h, 3 * s2 - 2 * s
    position = [h00 * a + h10 * va + h01 * b + h11 * vb for a, va, b, vb in zip(p0, v0, p1, v1)]
    velocity = [d00 * a + d10 * va + d01 * b + d11 * vb for a, va, b, vb in zip(p0, v0, p1, v1)]
    return position, velocity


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
        self.knots, self.Q = knots_and_rows(times, Q, "Q")
        self.QD = as_matrix(QD, "QD", self.Q.shape)
        self.QDD = None if QDD is None else as_matrix(QDD, "QDD", self.Q.shape)
        self.q_start, self.q_goal = self.Q[0].copy(), self.Q[-1].copy()
        self.duration = float(self.knots[-1])

    def _evaluate(self, ts):
        i = segment_index(self.knots, ts)
        t0 = self.knots[i]
        h = self.knots[i + 1] - t0
        u = ts - t0
        q, qd, qdd = hermite(u, h, self.Q[i], self.Q[i + 1],
                              self.QD[i], self.QD[i + 1])
        if self.QDD is not None:
            w = (u / h)[:, None]
            qdd = (1.0 - w) * self.QDD[i] + w * self.QDD[i + 1]
        return q, qd, qdd
