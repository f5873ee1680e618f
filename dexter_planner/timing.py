"""Time laws and timing of joint moves (pure numpy): quintic law, synchronised trapezoid, scaling.

Seed 000: quintic law and its minimum time; seed 004: trapezoid with
multi-joint synchronisation and kinematic time scaling (section 7.4).
"""

import math

import numpy as np

from dexter_model.trajectory import as_limits, as_vector, positive_scalar

__all__ = [
    "QUINTIC_PEAK_VELOCITY",
    "QUINTIC_PEAK_ACCELERATION",
    "checked_duration",
    "quintic_law",
    "quintic_min_time",
    "trapezoidal_timing",
    "scaled_limits",
    "time_scale_factor",
    "time_scaled",
    "path_time_law",
    "path_parameter_at",
]

#: max of dr/ds for the quintic law, reached at s = 1/2.
QUINTIC_PEAK_VELOCITY = 15.0 / 8.0
#: max of |d2r/ds2| for the quintic law, reached at s = 1/2 -+ sqrt(3)/6.
QUINTIC_PEAK_ACCELERATION = 10.0 / math.sqrt(3.0)


def checked_duration(duration, minimum, limits="vmax/amax"):
    """``duration`` (s) validated against the minimum the limits allow; ``None`` gives the minimum.

    A relative slack of 1e-12 lets a computed minimum be passed back.
    """
    if duration is None:
        return minimum
    value = positive_scalar(duration, "duration", allow_zero=True)
    if value < minimum * (1.0 - 1e-12):
        raise ValueError(f"duration {value:.6g} s is shorter than the minimum {minimum:.6g} s allowed by {limits}")
    return value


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
    d = np.abs(as_vector(delta, "delta"))
    n = d.shape[0]
    v = as_limits(vmax, "vmax", n)
    a = as_limits(amax, "amax", n)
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
    d = np.abs(as_vector(delta, "delta"))
    n = d.shape[0]
    v = as_limits(vmax, "vmax", n)
    a = as_limits(amax, "amax", n)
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
        ``k >= 1``; :func:`time_scaled` applies it. Only as good as the
        sampling: peaks between samples are not seen.
    """
    qd = np.atleast_2d(np.asarray(qd, dtype=float))
    qdd = np.atleast_2d(np.asarray(qdd, dtype=float))
    if qd.shape != qdd.shape:
        raise ValueError(f"qd shape {qd.shape} differs from qdd shape {qdd.shape}")
    if not (np.all(np.isfinite(qd)) and np.all(np.isfinite(qdd))):
        raise ValueError("qd and qdd must be finite")
    n = qd.shape[1]
    v = as_limits(vmax, "vmax", n)
    a = as_limits(amax, "amax", n)
    if qd.shape[0] == 0:
        return 1.0
    k_vel = float(np.max(np.max(np.abs(qd), axis=0) / v))
    k_acc = math.sqrt(float(np.max(np.max(np.abs(qdd), axis=0) / a)))
    return max(1.0, k_vel, k_acc)


def time_scaled(times, qd, qdd, vmax, amax):
    """A sampled trajectory played just slow enough to stay within the limits (seed 004 §7.4).

    The planner's one kinematic time scaling: the same positions, at the
    times stretched by ``k`` = :func:`time_scale_factor`, so the velocities
    divide by ``k`` and the accelerations by ``k**2``. A factor within
    ``1e-9`` of 1 is rounding, not an excess: nothing is scaled then.

    Parameters
    ----------
    times : array_like, shape (m,)
        Sample times [s].
    qd, qdd : array_like, shape (m, n)
        Sampled velocities [rad/s] and accelerations [rad/s^2].
    vmax, amax : array_like, shape (n,) or scalar
        Limits, > 0.

    Returns
    -------
    times, qd, qdd : ndarray
        The scaled samples (the ones given when ``k`` is 1).
    k : float
        The factor applied, >= 1.
    """
    k = time_scale_factor(qd, qdd, vmax, amax)
    if k <= 1.0 + 1e-9:
        return times, qd, qdd, 1.0
    return times * k, qd / k, qdd / (k * k), k


def path_time_law(s, q, sdot_max, vmax, amax):
    """Time law along a sampled joint path within joint speed and acceleration limits.

    The path is known at increasing parameters ``s_i`` (not evenly spaced:
    the IK refinement adds samples where the joints turn quickly). The law
    is the classic phase-plane integration on that grid: with ``x = sdot^2``
    and a constant ``sddot = u_i`` on each interval, ``x_{i+1} = x_i + 2 u_i
    ds_i``; joint ``j`` has ``qd = q' sdot`` and ``qdd = q' u + q'' x``.
    ``x_i`` is capped by ``sdot_max(s_i)^2`` (the nominal law: the line's
    Cartesian speed limit, rest at both ends), by the speed limits on both
    adjacent intervals and by the largest ``x`` for which some ``u`` keeps
    every joint within its acceleration; a forward pass then accelerates as
    hard as the limits allow and a backward pass brakes as hard, each ``x_i``
    being the smaller of the two. Derivatives ``q'`` and ``q''`` are finite
    differences on the grid, so the limits hold to the grid's resolution:
    check the sampled result.

    Parameters
    ----------
    s : array_like, shape (m,)
        Increasing path parameters, m >= 2.
    q : array_like, shape (m, n)
        Joint positions at ``s`` [rad].
    sdot_max : array_like, shape (m,)
        Largest path rate at each ``s`` [1/s]; 0 at the ends for rest there.
    vmax, amax : array_like, shape (n,)
        Joint speed [rad/s] and acceleration [rad/s^2] limits, > 0.

    Returns
    -------
    t, sdot, sddot : ndarray
        Times of the samples from the start [s] (shape (m,)), the path rate
        there [1/s] (shape (m,)) and the constant path acceleration on each
        interval [1/s^2] (shape (m - 1,)).
    """
    s = np.asarray(s, dtype=float)
    q = np.asarray(q, dtype=float)
    vmax = np.asarray(vmax, dtype=float)
    amax = np.asarray(amax, dtype=float)
    ds = np.diff(s)
    if s.size < 2 or np.any(ds <= 0.0):
        raise ValueError("the path parameters must increase, at least two of them")
    slope = np.diff(q, axis=0) / ds[:, None]
    qp = np.gradient(q, s, axis=0)
    qpp = np.gradient(qp, s, axis=0)
    cap = np.asarray(sdot_max, dtype=float) ** 2
    # Speed limits on both intervals next to each sample.
    with np.errstate(divide="ignore"):
        x_speed = np.min((vmax / np.abs(slope)) ** 2, axis=1)
    cap[:-1] = np.minimum(cap[:-1], x_speed)
    cap[1:] = np.minimum(cap[1:], x_speed)
    # Acceleration: joint j bounds u within [-A_j / |q'_j|, A_j / |q'_j|] - (q''_j / q'_j) x; some u exists for
    # every pair (j, k) only while (beta_j - beta_k) x <= A_k / |q'_k| + A_j / |q'_j|. Joints at rest along the
    # path (q' = 0) only bound x by A / |q''|.
    tiny = 1e-12
    moving = np.abs(qp) > tiny
    reach = np.where(moving, amax / np.where(moving, np.abs(qp), 1.0), np.inf)
    beta = np.where(moving, -qpp / np.where(moving, qp, 1.0), 0.0)
    with np.errstate(invalid="ignore", divide="ignore"):
        gap = beta[:, :, None] - beta[:, None, :]
        room = reach[:, :, None] + reach[:, None, :]
        pair = np.where(gap > 0.0, room / gap, np.inf)
        still = np.where(~moving & (np.abs(qpp) > tiny), amax / np.abs(qpp), np.inf)
    cap = np.minimum(cap, np.minimum(pair.reshape(s.size, -1).min(axis=1), still.min(axis=1)))

    def u_bounds(i, x):
        lo = np.max(np.where(moving[i], -reach[i] + beta[i] * x, -np.inf))
        hi = np.min(np.where(moving[i], reach[i] + beta[i] * x, np.inf))
        return lo, hi

    x = cap.copy()
    x[0] = min(x[0], cap[0])
    for i in range(s.size - 1):
        _, hi = u_bounds(i, x[i])
        x[i + 1] = min(x[i + 1], max(x[i] + 2.0 * ds[i] * hi, 0.0))
    for i in range(s.size - 2, -1, -1):
        lo, _ = u_bounds(i + 1, x[i + 1])
        x[i] = min(x[i], max(x[i + 1] - 2.0 * ds[i] * lo, 0.0))
    sdot = np.sqrt(np.maximum(x, 0.0))
    rate = sdot[:-1] + sdot[1:]
    if np.any(rate <= 0.0):
        i = int(np.argmin(rate))
        raise ValueError(f"the path cannot move between s = {s[i]:.6g} and {s[i + 1]:.6g} within the limits")
    t = np.concatenate(([0.0], np.cumsum(2.0 * ds / rate)))
    sddot = (x[1:] - x[:-1]) / (2.0 * ds)
    return t, sdot, sddot


def path_parameter_at(times, t, sdot, sddot, s):
    """Path parameter at ``times`` under the law of :func:`path_time_law`.

    Parameters
    ----------
    times : array_like, shape (k,)
        Times [s], within ``[0, t[-1]]``.
    t, sdot, sddot, s : ndarray
        The law's sample times [s], rates [1/s], interval accelerations [1/s^2] and path parameters.

    Returns
    -------
    s_values, interval : ndarray, shape (k,)
        ``s(times)`` and the index of the law's interval that holds each time.
    """
    times = np.asarray(times, dtype=float)
    i = np.clip(np.searchsorted(t, times, side="right") - 1, 0, s.size - 2)
    tau = times - t[i]
    value = s[i] + sdot[i] * tau + 0.5 * sddot[i] * tau * tau
    return np.clip(value, s[i], s[i + 1]), i
