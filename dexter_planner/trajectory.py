"""Joint-space trajectory generators (pure numpy, no ROS).

Every generator is a :class:`dexter_model.trajectory.Trajectory` (sampling,
clamping and units are described there). Profiles (seed 000: quintic law;
seed 004: trapezoid with multi-joint synchronisation, cubic splines, kinematic
scaling section 7.4):

- :class:`Quintic` -- ``r(s) = 10 s^3 - 15 s^4 + 6 s^5``, C2, rest to rest.
- :class:`Trapezoidal` -- synchronised trapezoidal velocity, minimum time.
- :class:`CubicSpline` -- C2 cubic spline through via points.
- :class:`QuinticHermite` -- quintic through via points with given velocities and accelerations.

The time laws they use, and the kinematic time scaling of sampled
trajectories, live in :mod:`dexter_planner.timing`; trajectories
given by samples (:class:`~dexter_model.trajectory.SampledTrajectory`) in
:mod:`dexter_model.trajectory`.
"""

import numpy as np

from dexter_model.trajectory import Trajectory, as_limits, as_matrix, as_vector, hermite, knots_and_rows, segment_index

from .timing import checked_duration, quintic_law, quintic_min_time, trapezoidal_timing

__all__ = ["Quintic", "Trapezoidal", "CubicSpline", "QuinticHermite"]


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
        self.q_start = as_vector(q0, "q0")
        self.q_goal = as_vector(q1, "q1", self.n)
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
        self.q_start = as_vector(q0, "q0")
        n = self.n
        self.q_goal = as_vector(q1, "q1", n)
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
        vmax, amax = as_limits(vmax, "vmax", n), as_limits(amax, "amax", n)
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
        Start and end velocities [rad/s]; default 0. Acceleration is not
        zero at the ends. The clamping outside ``[0, duration]`` still
        returns zero velocity, so with non-zero ``v0``/``v1`` do not sample
        outside. Two knots make it the cubic point to point with these end
        velocities.

    Attributes
    ----------
    knots : ndarray, shape (k,)
        Knot times from 0 [s].
    velocities : ndarray, shape (k, n)
        Velocities at the knots [rad/s].
    """

    def __init__(self, times, points, v0=None, v1=None):
        self.knots, self.points = knots_and_rows(times, points, "points")
        n = self.points.shape[1]
        self.q_start, self.q_goal = self.points[0].copy(), self.points[-1].copy()
        self.duration = float(self.knots[-1])
        v0 = as_vector(0.0 if v0 is None else v0, "v0", n, broadcast=True)
        v1 = as_vector(0.0 if v1 is None else v1, "v1", n, broadcast=True)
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
        i = segment_index(self.knots, ts)
        t0 = self.knots[i]
        return hermite(ts - t0, self.knots[i + 1] - t0,
                        self.points[i], self.points[i + 1],
                        self.velocities[i], self.velocities[i + 1])


class QuinticHermite(Trajectory):
    """Piecewise quintic through via points with given velocities and accelerations (C2).

    On each interval ``[t_i, t_i + h]`` the quintic matches position, velocity
    and acceleration at both ends (what joint_trajectory_controller does with
    such points). In the normalised time ``s = u / h``, with the defects
    ``D = q1 - q0 - v0 h - a0 h^2 / 2``, ``V = (v1 - v0 - a0 h) h`` and
    ``A = (a1 - a0) h^2``::

        q(s) = q0 + v0 h s + a0 h^2 s^2 / 2 + c3 s^3 + c4 s^4 + c5 s^5
        c3 = 10 D - 4 V + A / 2,  c4 = -15 D + 7 V - A,  c5 = 6 D - 3 V + A / 2

    Parameters
    ----------
    times : array_like, shape (k,)
        Strictly increasing knot times [s], k >= 2; trajectory time is measured from ``times[0]``.
    Q, QD, QDD : array_like, shape (k, n)
        Positions [rad], velocities [rad/s] and accelerations [rad/s^2] at the knots.
    """

    def __init__(self, times, Q, QD, QDD):
        self.knots, self.Q = knots_and_rows(times, Q, "Q")
        self.QD = as_matrix(QD, "QD", self.Q.shape)
        self.QDD = as_matrix(QDD, "QDD", self.Q.shape)
        self.q_start, self.q_goal = self.Q[0].copy(), self.Q[-1].copy()
        self.duration = float(self.knots[-1])

    def _evaluate(self, ts):
        i = segment_index(self.knots, ts)
        h = (self.knots[i + 1] - self.knots[i])[:, None]
        s = ((ts - self.knots[i])[:, None]) / h
        q0, v0, a0 = self.Q[i], self.QD[i], self.QDD[i]
        q1, v1, a1 = self.Q[i + 1], self.QD[i + 1], self.QDD[i + 1]
        D = q1 - q0 - v0 * h - 0.5 * a0 * h * h
        V = (v1 - v0 - a0 * h) * h
        A = (a1 - a0) * h * h
        c3 = 10.0 * D - 4.0 * V + 0.5 * A
        c4 = -15.0 * D + 7.0 * V - A
        c5 = 6.0 * D - 3.0 * V + 0.5 * A
        q = q0 + s * (v0 * h + s * (0.5 * a0 * h * h + s * (c3 + s * (c4 + s * c5))))
        qd = (v0 * h + s * (a0 * h * h + s * (3.0 * c3 + s * (4.0 * c4 + s * 5.0 * c5)))) / h
        qdd = (a0 * h * h + s * (6.0 * c3 + s * (12.0 * c4 + s * 20.0 * c5))) / (h * h)
        return q, qd, qdd
