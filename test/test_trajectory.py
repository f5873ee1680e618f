"""Unit tests of the quintic and trapezoidal time laws and profiles (pure numpy, no ROS)."""

import math

import numpy as np
import pytest

from dexter_planner.timing import (
    QUINTIC_PEAK_ACCELERATION, QUINTIC_PEAK_VELOCITY, quintic_law, quintic_min_time, trapezoidal_timing)
from dexter_planner.trajectory import Quintic, Trapezoidal
from trajectory_cases import assert_derivatives_consistent, assert_within_limits, dense, make_case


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
