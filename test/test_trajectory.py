"""Unit tests of dexter_planner.trajectory (pure numpy, no ROS)."""

import math

import numpy as np
import pytest
import scipy.interpolate

from dexter_model.trajectory import SampledTrajectory, Trajectory
from dexter_planner.timing import (
    QUINTIC_PEAK_ACCELERATION, QUINTIC_PEAK_VELOCITY, quintic_law, quintic_min_time, scaled_limits,
    time_scale_factor, trapezoidal_timing)
from dexter_planner.trajectory import Cubic, CubicSpline, Quintic, ScaledTrajectory, Trapezoidal

# relative slack on limit checks: rounding only
LIMIT_TOL = 1e-9


def make_case(seed, n=8, short=False):
    """Seeded random move; ``short`` shrinks it so the trapezoid is a triangle."""
    rng = np.random.default_rng(seed)
    q0 = rng.uniform(-2.0, 2.0, n)
    # mix of long moves, short (triangular) moves and still joints
    scale = rng.choice([1e-3, 0.05, 1.0, 2.5], n)
    q1 = q0 + rng.choice([-1.0, 1.0], n) * rng.uniform(0.1, 1.0, n) * scale
    still = rng.random(n) < 0.2
    q1[still] = q0[still]
    if short:
        q1 = q0 + 0.01 * (q1 - q0)
    vmax = rng.uniform(0.2, 2.0, n)
    amax = rng.uniform(0.2, 8.0, n)
    return q0, q1, vmax, amax


def dense(traj, m=20001):
    ts = np.linspace(0.0, traj.duration, m)
    return (ts,) + traj.sample_many(ts)


def assert_within_limits(QD, QDD, vmax, amax):
    assert np.all(np.max(np.abs(QD), axis=0) <= vmax * (1 + LIMIT_TOL))
    assert np.all(np.max(np.abs(QDD), axis=0) <= amax * (1 + LIMIT_TOL))


def assert_derivatives_consistent(traj, ts, eps=1e-6, rtol=1e-5):
    """Central differences of q and qd match the returned qd and qdd."""
    q_p, qd_p, _ = traj.sample_many(ts + eps)
    q_m, qd_m, _ = traj.sample_many(ts - eps)
    _, qd, qdd = traj.sample_many(ts)
    scale_v = 1.0 + np.max(np.abs(qd))
    scale_a = 1.0 + np.max(np.abs(qdd))
    np.testing.assert_allclose((q_p - q_m) / (2 * eps), qd, atol=rtol * scale_v)
    np.testing.assert_allclose((qd_p - qd_m) / (2 * eps), qdd, atol=rtol * scale_a)


# --------------------------------------------------------------------------
# quintic
# --------------------------------------------------------------------------

def test_quintic_law_values():
    r, dr, ddr = quintic_law(np.array([0.0, 0.5, 1.0]))
    np.testing.assert_array_equal(r, [0.0, 0.5, 1.0])
    np.testing.assert_array_equal(dr[[0, 2]], 0.0)
    np.testing.assert_array_equal(ddr, 0.0)
    assert dr[1] == pytest.approx(QUINTIC_PEAK_VELOCITY)
    tau = np.linspace(0, 1, 200001)
    _, dr, ddr = quintic_law(tau)
    assert np.max(dr) == pytest.approx(15 / 8, rel=1e-9)
    assert np.max(np.abs(ddr)) == pytest.approx(QUINTIC_PEAK_ACCELERATION, rel=1e-8)


def test_quintic_min_time_hand_worked():
    # Case 1 (velocity bound): D = 0.8 rad, kv = 1 rad/s, ka = 100 rad/s^2.
    #   15 * 0.8 / (8 * 1) = 12 / 8 = 1.5 s
    #   sqrt(10 * 0.8 / (sqrt(3) * 100)) = sqrt(8 / 173.2) = 0.215 s
    #   -> t_f = 1.5 s
    assert quintic_min_time([0.8], [1.0], [100.0]) == pytest.approx(1.5, rel=1e-15)
    # Case 2 (acceleration bound, two joints): D = [0.4 sqrt(3), -0.1] rad,
    # kv = [1, 1] rad/s, ka = [1, 10] rad/s^2.
    #   joint 0: 15 * 0.6928 / 8 = 1.299 s;
    #            sqrt(10 * 0.4 sqrt(3) / (sqrt(3) * 1)) = sqrt(4) = 2 s
    #   joint 1: 15 * 0.1 / 8 = 0.1875 s; sqrt(1 / (10 sqrt(3))) = 0.240 s
    #   -> t_f = max(2, 0.240) = 2 s (sign of D does not matter)
    t = quintic_min_time([0.4 * math.sqrt(3), -0.1], [1.0, 1.0], [1.0, 10.0])
    assert t == pytest.approx(2.0, rel=1e-14)
    assert quintic_min_time(np.zeros(3), 1.0, 1.0) == 0.0


@pytest.mark.parametrize("short", [False, True], ids=["long", "short"])
@pytest.mark.parametrize("seed", range(20))
def test_quintic_boundaries_and_limits(seed, short):
    q0, q1, vmax, amax = make_case(seed, short=short)
    traj = Quintic(q0, q1, vmax, amax)
    assert traj.duration == pytest.approx(quintic_min_time(q1 - q0, vmax, amax))
    for t, q in ((0.0, q0), (traj.duration, q1)):
        qs, qd, qdd = traj.sample(t)
        np.testing.assert_allclose(qs, q, atol=1e-12)
        np.testing.assert_allclose(qd, 0.0, atol=1e-12)
        np.testing.assert_allclose(qdd, 0.0, atol=1e-12)
    _, Q, QD, QDD = dense(traj)
    assert_within_limits(QD, QDD, vmax, amax)
    # minimum time: some joint sits on one of its limits
    peak_v = np.max(np.abs(QD), axis=0) / vmax
    peak_a = np.max(np.abs(QDD), axis=0) / amax
    assert max(peak_v.max(), peak_a.max()) == pytest.approx(1.0, rel=1e-6)
    assert_derivatives_consistent(traj, np.linspace(0.01, 0.99, 37) * traj.duration)


def test_quintic_duration_override():
    q0, q1, vmax, amax = np.zeros(2), np.array([1.0, -0.5]), 1.0, 1.0
    tmin = quintic_min_time(q1 - q0, vmax, amax)
    slow = Quintic(q0, q1, vmax, amax, duration=2 * tmin)
    assert slow.duration == 2 * tmin
    np.testing.assert_allclose(slow.sample(slow.duration)[0], q1, atol=1e-12)
    assert Quintic(q0, q1, vmax, amax, duration=tmin).duration == tmin
    with pytest.raises(ValueError, match=r"shorter than the minimum 2\.40"):
        Quintic(q0, q1, vmax, amax, duration=0.5 * tmin)


def test_zero_displacement_profiles():
    q = np.array([0.3, -0.2])
    for traj in (Quintic(q, q, 1.0, 1.0), Trapezoidal(q, q, 1.0, 1.0)):
        assert traj.duration == 0.0
        for t in (-1.0, 0.0, 1.0):
            qs, qd, qdd = traj.sample(t)
            np.testing.assert_array_equal(qs, q)
            np.testing.assert_array_equal(qd, 0.0)
        Q, QD, QDD = traj.sample_many([-1.0, 0.0, 2.0])
        np.testing.assert_array_equal(Q, np.tile(q, (3, 1)))
        assert not np.any(np.isnan(QDD))


# --------------------------------------------------------------------------
# trapezoid
# --------------------------------------------------------------------------

def brute_force_trapezoid_time(delta, vmax, amax, m=400001):
    """Minimum common T over a fine grid of blend times (independent check).

    For a given ta the earliest deceleration start c = T - ta must satisfy
    c >= D/vmax, c >= D/(amax ta) for every joint and c >= ta.
    """
    d = np.abs(delta)
    ta = np.linspace(1e-6, 20.0, m)
    c = np.maximum.reduce([np.full(m, np.max(d / vmax)),
                           np.max(d / amax) / ta, ta])
    return float(np.min(ta + c))


def test_trapezoid_single_joint_hand_worked():
    # D = 1, V = 1, A = 2: D > V^2 / A = 0.5, so trapezoid: ta = V/A = 0.5 s,
    # T = D/V + V/A = 1.5 s.
    traj = Trapezoidal([0.0], [1.0], [1.0], [2.0])
    assert traj.ta == pytest.approx(0.5) and traj.duration == pytest.approx(1.5)
    # D = 0.1: triangle, ta = sqrt(D/A) = 0.2236 s, T = 2 ta, peak 0.447 < V
    tri = Trapezoidal([0.0], [0.1], [1.0], [2.0])
    assert tri.duration == pytest.approx(2 * math.sqrt(0.05))
    assert tri.ta == pytest.approx(tri.duration / 2)
    assert tri.v_cruise[0] == pytest.approx(2.0 * math.sqrt(0.05))


def test_trapezoid_mixed_ratios_beat_naive_rule():
    # joint 0 alone: ta = 0.01, T = 1.01; joint 1 alone: triangle T = 0.894.
    # Seed 004's rule (use the slowest joint's ta, T) would ask joint 1 for
    # 0.2 / (0.01 * 1) = 20 rad/s^2 > 1. The common optimum: c = max(1, sqrt(0.2))
    # = 1, ta = 0.2 / 1 = 0.2, T = 1.2.
    delta, vmax, amax = np.array([1.0, 0.2]), np.array([1.0, 10.0]), np.array([100.0, 1.0])
    ta, T = trapezoidal_timing(delta, vmax, amax)
    assert (ta, T) == (pytest.approx(0.2), pytest.approx(1.2))
    traj = Trapezoidal(np.zeros(2), delta, vmax, amax)
    _, _, QD, QDD = dense(traj)
    assert_within_limits(QD, QDD, vmax, amax)
    assert brute_force_trapezoid_time(delta, vmax, amax) == pytest.approx(T, rel=1e-4)


@pytest.mark.parametrize("short", [False, True], ids=["long", "short"])
@pytest.mark.parametrize("seed", range(30))
def test_trapezoid_random(seed, short):
    q0, q1, vmax, amax = make_case(seed, short=short)
    traj = Trapezoidal(q0, q1, vmax, amax)
    T, ta = traj.duration, traj.ta[0]
    assert np.all(traj.ta == ta)  # phase synchronisation: one blend time
    assert 0.0 < ta <= T / 2 * (1 + 1e-12)
    if short:  # triangular: no cruise phase, no joint at its velocity limit
        assert ta == pytest.approx(T / 2, rel=1e-12)
        assert np.all(np.abs(traj.v_cruise) < vmax)
    # boundaries: positions and zero end velocities (acceleration is not 0)
    for t, q in ((0.0, q0), (T, q1)):
        qs, qd, _ = traj.sample(t)
        np.testing.assert_allclose(qs, q, atol=1e-12)
        np.testing.assert_allclose(qd, 0.0, atol=1e-12)
    ts, Q, QD, QDD = dense(traj)
    assert_within_limits(QD, QDD, vmax, amax)
    # shared ta: some joint always uses its full acceleration
    peak_a = np.max(np.abs(QDD), axis=0) / amax
    assert peak_a.max() == pytest.approx(1.0, rel=1e-9)
    # minimum common time, checked against an independent brute force
    assert T == pytest.approx(brute_force_trapezoid_time(q1 - q0, vmax, amax), rel=1e-4)
    # no joint can be faster than its own minimum time
    single = [Trapezoidal(q0[[j]], q1[[j]], vmax[[j]], amax[[j]]).duration
              for j in range(len(q0))]
    assert T >= max(single) * (1 - 1e-12)
    # synchronised: every moving joint is still moving just before T and all
    # are still at T
    moving = q1 != q0
    _, qd_late, _ = traj.sample(T * (1 - 1e-6))
    assert np.all(qd_late[moving] != 0.0)
    assert np.all(qd_late[~moving] == 0.0)
    # monotonic progress (no overshoot)
    progress = (Q - q0)[:, moving] / (q1 - q0)[moving]
    assert np.all(np.diff(progress, axis=0) >= -1e-12)
    # derivative consistency away from the acceleration jumps
    t = np.linspace(0.003, 0.997, 51) * T
    t = t[(np.abs(t - ta) > 1e-4) & (np.abs(t - (T - ta)) > 1e-4)]
    assert_derivatives_consistent(traj, t)


@pytest.mark.parametrize("short", [False, True], ids=["long", "short"])
@pytest.mark.parametrize("seed", range(30))
def test_trapezoid_time_sync_random(seed, short):
    q0, q1, vmax, amax = make_case(seed, short=short)
    traj = Trapezoidal(q0, q1, vmax, amax, sync="time")
    phase = Trapezoidal(q0, q1, vmax, amax)
    T = traj.duration
    single = [Trapezoidal(q0[[j]], q1[[j]], vmax[[j]], amax[[j]]).duration
              for j in range(len(q0))]
    # as short as the slowest joint alone, never longer than phase sync
    assert T == pytest.approx(max(single), rel=1e-12)
    assert T <= phase.duration * (1 + 1e-12)
    moving = q1 != q0
    assert np.all(traj.ta[moving] > 0) and np.all(traj.ta <= T / 2 * (1 + 1e-9))
    for t, q in ((0.0, q0), (T, q1)):
        qs, qd, _ = traj.sample(t)
        np.testing.assert_allclose(qs, q, atol=1e-12)
        np.testing.assert_allclose(qd, 0.0, atol=1e-12)
    _, Q, QD, QDD = dense(traj)
    assert_within_limits(QD, QDD, vmax, amax)
    # every moving joint uses its full acceleration and arrives at T
    np.testing.assert_allclose(np.abs(traj.accel[moving]), amax[moving], rtol=1e-9)
    _, qd_late, _ = traj.sample(T * (1 - 1e-6))
    assert np.all(qd_late[moving] != 0.0)
    t = np.linspace(0.003, 0.997, 51) * T
    near_jump = np.any(np.abs(t[:, None] - traj.ta) < 1e-4, axis=1) | np.any(
        np.abs(t[:, None] - (T - traj.ta)) < 1e-4, axis=1)
    assert_derivatives_consistent(traj, t[~near_jump])


def test_trapezoid_sync_modes_agree_for_equal_ratios():
    vmax = np.array([1.0, 2.0, 0.5])
    q0, q1 = np.zeros(3), np.array([1.0, -0.7, 0.2])
    a, b = Trapezoidal(q0, q1, vmax, 3 * vmax), Trapezoidal(q0, q1, vmax, 3 * vmax, sync="time")
    assert a.duration == pytest.approx(b.duration, rel=1e-12)
    with pytest.raises(ValueError, match="sync must be 'phase' or 'time'"):
        Trapezoidal(q0, q1, vmax, vmax, sync="joint")
    assert Trapezoidal(q0, q0, vmax, vmax, sync="time").duration == 0.0


def test_trapezoid_equal_ratios_is_limiting_joint_rule():
    # same vmax/amax ratio for all joints: the slowest joint's own profile
    vmax = np.deg2rad([25, 25, 35, 35, 45, 45, 60, 60.0])
    amax = 2 * vmax
    delta = np.deg2rad([90, 0, -40, 0, 10, 0, -30, 20.0])
    T = Trapezoidal(np.zeros(8), delta, vmax, amax).duration
    single = max(Trapezoidal([0.0], [delta[j]], [vmax[j]], [amax[j]]).duration
                 for j in range(8))
    assert T == pytest.approx(single, rel=1e-12)
    # J0: 90 deg at 25 deg/s, 50 deg/s^2: T = 90/25 + 25/50 = 4.1 s
    assert T == pytest.approx(4.1, rel=1e-12)


# --------------------------------------------------------------------------
# cubic and spline
# --------------------------------------------------------------------------

def test_cubic_boundaries():
    q0, q1 = np.array([0.0, 1.0]), np.array([1.0, -1.0])
    v0, v1 = np.array([0.5, 0.0]), np.array([-0.2, 0.3])
    traj = Cubic(q0, q1, 2.0, v0, v1)
    q, qd, _ = traj.sample(0.0)
    np.testing.assert_allclose(q, q0, atol=1e-12)
    np.testing.assert_allclose(qd, v0, atol=1e-12)
    q, qd, _ = traj.sample(2.0)
    np.testing.assert_allclose(q, q1, atol=1e-12)
    np.testing.assert_allclose(qd, v1, atol=1e-12)
    rest = Cubic(q0, q1, 2.0)
    np.testing.assert_allclose(rest.sample(2.0)[1], 0.0, atol=1e-12)
    # peak of the rest-to-rest cubic (seed 004 §7.4): 3L/(2T) and 6L/T^2
    _, _, QD, QDD = dense(rest)
    np.testing.assert_allclose(np.max(np.abs(QD), axis=0), 1.5 * np.abs(q1 - q0) / 2.0)
    np.testing.assert_allclose(np.max(np.abs(QDD), axis=0), 6 * np.abs(q1 - q0) / 4.0)
    assert_derivatives_consistent(traj, np.linspace(0.01, 1.99, 17))


@pytest.mark.parametrize("seed", range(8))
def test_spline_matches_scipy(seed):
    rng = np.random.default_rng(100 + seed)
    k, n = rng.integers(2, 12), 3
    times = 1.5 + np.cumsum(rng.uniform(0.05, 1.0, k))
    points = rng.uniform(-2, 2, (k, n))
    v0, v1 = rng.uniform(-1, 1, n), rng.uniform(-1, 1, n)
    for bv0, bv1 in ((None, None), (v0, v1)):
        spline = CubicSpline(times, points, bv0, bv1)
        a = np.zeros(n) if bv0 is None else bv0
        b = np.zeros(n) if bv1 is None else bv1
        ref = scipy.interpolate.CubicSpline(times, points, bc_type=((1, a), (1, b)))
        ts = np.linspace(0.0, spline.duration, 997)
        Q, QD, QDD = spline.sample_many(ts)
        np.testing.assert_allclose(Q, ref(times[0] + ts), atol=1e-10)
        np.testing.assert_allclose(QD, ref(times[0] + ts, 1), atol=1e-9)
        np.testing.assert_allclose(QDD, ref(times[0] + ts, 2), atol=1e-8)
        # through the via points, with the requested end velocities
        Qk, QDk, _ = spline.sample_many(times - times[0])
        np.testing.assert_allclose(Qk, points, atol=1e-12)
        np.testing.assert_allclose(QDk[[0, -1]], [a, b], atol=1e-12)
    if bv0 is not None and k > 2:
        np.testing.assert_allclose(spline.velocities, ref(times, 1), atol=1e-9)


def test_spline_clamped_rest_default():
    spline = CubicSpline([0.0, 1.0, 3.0], [[0.0], [1.0], [0.5]])
    assert spline.duration == 3.0
    np.testing.assert_allclose(spline.sample(0.0)[1], 0.0, atol=1e-12)
    np.testing.assert_allclose(spline.sample(3.0)[1], 0.0, atol=1e-12)
    np.testing.assert_allclose(spline.sample(-1.0)[0], [0.0])
    np.testing.assert_allclose(spline.sample(9.0)[0], [0.5])
    assert_derivatives_consistent(spline, np.array([0.3, 0.9, 1.2, 2.5]))


# --------------------------------------------------------------------------
# sampled, scaled, limits helpers
# --------------------------------------------------------------------------

def test_sampled_trajectory_reproduces_smooth_motion():
    q0, q1 = np.array([0.0, 1.0, -0.5]), np.array([1.2, -0.4, 0.5])
    ref = Quintic(q0, q1, 1.0, 2.0)
    times = np.linspace(0.0, ref.duration, 101) + 10.0  # any time origin
    Q, QD, QDD = ref.sample_many(times - 10.0)
    for qdd_in in (QDD, None):
        traj = SampledTrajectory(times, Q, QD, qdd_in)
        assert traj.duration == pytest.approx(ref.duration)
        np.testing.assert_allclose(traj.sample_many(times - 10.0)[0], Q, atol=1e-12)
        ts = np.linspace(0.0, ref.duration, 1013)
        q, qd, qdd = traj.sample_many(ts)
        rq, rqd, rqdd = ref.sample_many(ts)
        np.testing.assert_allclose(q, rq, atol=1e-7)
        np.testing.assert_allclose(qd, rqd, atol=1e-4)
        np.testing.assert_allclose(qdd, rqdd, atol=5e-2 if qdd_in is None else 2e-3)
    # velocity is the derivative of the Hermite position
    t = np.linspace(0.013, 0.987, 23) * traj.duration
    eps = 1e-6
    dq = (traj.sample_many(t + eps)[0] - traj.sample_many(t - eps)[0]) / (2 * eps)
    np.testing.assert_allclose(dq, traj.sample_many(t)[1], atol=1e-6)


def test_scaled_trajectory():
    base = Trapezoidal([0.0, 0.0], [1.0, -2.0], 1.0, 2.0)
    k = 2.5
    slow = ScaledTrajectory(base, k)
    assert slow.duration == pytest.approx(k * base.duration)
    for t in np.linspace(0, base.duration, 9):
        q, qd, qdd = base.sample(t)
        qs, qds, qdds = slow.sample(k * t)
        np.testing.assert_allclose(qs, q, atol=1e-12)
        np.testing.assert_allclose(qds, qd / k, atol=1e-12)
        np.testing.assert_allclose(qdds, qdd / k ** 2, atol=1e-12)
    np.testing.assert_allclose(slow.sample(slow.duration)[0], [1.0, -2.0], atol=1e-12)


def test_time_scaling_makes_limits_hold():
    vmax, amax = np.array([1.0, 0.5, 2.0]), np.array([2.0, 1.0, 1.0])
    fast = Cubic([0.0, 0.0, 0.0], [2.0, -1.0, 0.5], 0.8)
    _, _, QD, QDD = dense(fast, 4001)
    k = time_scale_factor(QD, QDD, vmax, amax)
    assert k > 1.0
    _, _, QD2, QDD2 = dense(ScaledTrajectory(fast, k), 4001)
    assert_within_limits(QD2, QDD2, vmax, amax)
    # smallest such k: one limit is met with equality
    ratio = max(np.max(np.abs(QD2) / vmax), np.max(np.abs(QDD2) / amax))
    assert ratio == pytest.approx(1.0, rel=1e-9)
    # already feasible -> 1
    assert time_scale_factor(QD2, QDD2, vmax, amax) == pytest.approx(1.0)
    assert time_scale_factor(QD / 10, QDD / 100, vmax, amax) == 1.0


def test_scaled_limits_stretch_time():
    vmax, amax = np.array([1.0, 2.0]), np.array([3.0, 1.0])
    q0, q1 = np.zeros(2), np.array([2.0, 0.3])
    v, a = scaled_limits(vmax, amax, 0.5)
    np.testing.assert_allclose(v, vmax * 0.5)
    np.testing.assert_allclose(a, amax * 0.25)
    for cls in (Trapezoidal, Quintic):
        full, half = cls(q0, q1, vmax, amax), cls(q0, q1, v, a)
        assert half.duration == pytest.approx(2 * full.duration, rel=1e-12)
    for bad in (0.0, -0.1, 1.5, float("nan"), float("inf")):
        with pytest.raises(ValueError, match=r"velocity ratio must be in \(0, 1\]"):
            scaled_limits(vmax, amax, bad)


# --------------------------------------------------------------------------
# clamping and common behaviour
# --------------------------------------------------------------------------

def all_profiles():
    q0, q1 = np.array([0.1, -0.3]), np.array([1.0, 0.4])
    return [Quintic(q0, q1, 1.0, 2.0), Trapezoidal(q0, q1, 1.0, 2.0),
            Cubic(q0, q1, 1.7), CubicSpline([0, 1, 2.0], [q0, [0.2, 0.2], q1]),
            SampledTrajectory([0.0, 1.0], [q0, q1], np.zeros((2, 2))),
            ScaledTrajectory(Quintic(q0, q1, 1.0, 2.0), 1.5)]


@pytest.mark.parametrize("traj", all_profiles(), ids=lambda t: type(t).__name__)
def test_clamping_and_vectorisation(traj):
    assert isinstance(traj, Trajectory)
    q, qd, qdd = traj.sample(-0.5)
    np.testing.assert_array_equal(q, traj.q_start)
    np.testing.assert_array_equal(qd, 0.0)
    np.testing.assert_array_equal(qdd, 0.0)
    q, qd, qdd = traj.sample(traj.duration + 0.5)
    np.testing.assert_array_equal(q, traj.q_goal)
    np.testing.assert_array_equal(qd, 0.0)
    np.testing.assert_array_equal(qdd, 0.0)
    ts = np.array([-1.0, 0.0, 0.3, traj.duration / 2, traj.duration, 99.0])
    Q, QD, QDD = traj.sample_many(ts)
    assert Q.shape == QD.shape == QDD.shape == (6, 2)
    for i, t in enumerate(ts):
        for got, want in zip((Q[i], QD[i], QDD[i]), traj.sample(t)):
            np.testing.assert_allclose(got, want, atol=1e-15)
    with pytest.raises(ValueError, match="finite"):
        traj.sample(float("nan"))
    with pytest.raises(ValueError, match="finite"):
        traj.sample_many([0.0, float("inf")])


# --------------------------------------------------------------------------
# bad input
# --------------------------------------------------------------------------

@pytest.mark.parametrize("build, message", [
    (lambda: Quintic([0, np.nan], [1, 1], 1, 1), r"q0\[1\] is not finite"),
    (lambda: Trapezoidal([0, 0], [1, np.inf], 1, 1), r"q1\[1\] is not finite"),
    (lambda: Quintic([0, 0], [1, 1], [1, 0], 1), r"vmax\[1\] must be > 0, got 0"),
    (lambda: Trapezoidal([0, 0], [1, 1], 1, [-2, 1]), r"amax\[0\] must be > 0, got -2"),
    (lambda: Trapezoidal([0, 0], [1, 1], [1, np.nan], 1), r"vmax\[1\] is not finite"),
    (lambda: Quintic([0, 0], [1, 1, 1], 1, 1), r"q1 has 3 values, expected 2"),
    (lambda: Trapezoidal([0, 0], [1, 1], [1, 1, 1], 1), r"vmax has 3 values, expected 2"),
    (lambda: Quintic([[0, 0]], [1, 1], 1, 1), r"q0 must be a 1-D array"),
    (lambda: Quintic([], [], 1, 1), r"q0 must not be empty"),
    (lambda: Cubic([0], [1], 0.0), r"duration must be finite and > 0"),
    (lambda: Cubic([0], [1], np.nan), r"duration must be finite and > 0"),
    (lambda: Cubic([0, 0], [1, 1], 1.0, v0=[1, 2, 3]), r"v0 has 3 values, expected 2"),
    (lambda: CubicSpline([0, 1, 1], [[0], [1], [2]]), r"strictly increasing"),
    (lambda: CubicSpline([0], [[0]]), r"at least 2"),
    (lambda: CubicSpline([0, 1], [[0], [1], [2]]), r"points must have shape \(2, n\)"),
    (lambda: CubicSpline([0, 1], [[0], [np.nan]]), r"points contains non-finite"),
    (lambda: SampledTrajectory([0, 1], [[0], [1]], [[0, 0], [1, 1]]), r"QD must have shape"),
    (lambda: ScaledTrajectory(Cubic([0], [1], 1.0), 0.0), r"k must be finite and > 0"),
    (lambda: ScaledTrajectory("x", 2.0), r"traj must be a Trajectory"),
    (lambda: time_scale_factor(np.zeros((3, 2)), np.zeros((3, 1)), 1, 1), r"differs"),
    (lambda: quintic_min_time([1.0], [0.0], [1.0]), r"vmax\[0\] must be > 0"),
])
def test_bad_input_messages(build, message):
    with pytest.raises(ValueError, match=message):
        build()
