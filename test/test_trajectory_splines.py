"""Unit tests of the spline, sampled and scaled trajectories, clamping and bad input (pure numpy, no ROS)."""

import numpy as np
import pytest
import scipy.interpolate

from dexter_model.trajectory import SampledTrajectory, Trajectory
from dexter_planner.timing import quintic_min_time, scaled_limits, time_scale_factor, time_scaled
from dexter_planner.trajectory import CubicSpline, Quintic, Trapezoidal
from trajectory_cases import assert_derivatives_consistent, assert_within_limits, dense


# cubic and spline
# --------------------------------------------------------------------------

def test_a_two_knot_spline_is_the_cubic_with_the_given_end_velocities():
    q0, q1 = np.array([0.0, 1.0]), np.array([1.0, -1.0])
    v0, v1 = np.array([0.5, 0.0]), np.array([-0.2, 0.3])
    traj = CubicSpline([0.0, 2.0], [q0, q1], v0, v1)
    q, qd, _ = traj.sample(0.0)
    np.testing.assert_allclose(q, q0, atol=1e-12)
    np.testing.assert_allclose(qd, v0, atol=1e-12)
    q, qd, _ = traj.sample(2.0)
    np.testing.assert_allclose(q, q1, atol=1e-12)
    np.testing.assert_allclose(qd, v1, atol=1e-12)
    rest = CubicSpline([0.0, 2.0], [q0, q1])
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


def test_time_scaling_plays_the_samples_k_times_slower():
    base = Trapezoidal([0.0, 0.0], [1.0, -2.0], 1.0, 2.0)
    ts, Q, QD, QDD = dense(base, 401)
    vmax, amax = np.array([0.4, 0.4]), np.array([2.0, 2.0])
    k = time_scale_factor(QD, QDD, vmax, amax)
    assert k == pytest.approx(2.5)  # J1's 1 rad/s against 0.4 rad/s
    slow_ts, slow_QD, slow_QDD, applied = time_scaled(ts, QD, QDD, vmax, amax)
    assert applied == k and slow_ts[-1] == pytest.approx(k * base.duration)
    np.testing.assert_allclose(slow_ts, k * ts, rtol=1e-15)
    np.testing.assert_allclose(slow_QD, QD / k, rtol=1e-15)
    np.testing.assert_allclose(slow_QDD, QDD / k ** 2, rtol=1e-15)
    # Within the limits already: the samples come back as they were.
    same = time_scaled(ts, QD, QDD, 1.0, 2.0)
    assert same[3] == 1.0 and all(a is b for a, b in zip(same[:3], (ts, QD, QDD)))


def test_time_scaling_makes_limits_hold():
    vmax, amax = np.array([1.0, 0.5, 2.0]), np.array([2.0, 1.0, 1.0])
    fast = CubicSpline([0.0, 0.8], [[0.0, 0.0, 0.0], [2.0, -1.0, 0.5]])
    ts, _, QD, QDD = dense(fast, 4001)
    k = time_scale_factor(QD, QDD, vmax, amax)
    assert k > 1.0
    _, QD2, QDD2, _ = time_scaled(ts, QD, QDD, vmax, amax)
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
            CubicSpline([0, 1.7], [q0, q1]), CubicSpline([0, 1, 2.0], [q0, [0.2, 0.2], q1]),
            SampledTrajectory([0.0, 1.0], [q0, q1], np.zeros((2, 2)))]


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
    (lambda: CubicSpline([0, 1], [[0, 0], [1, 1]], v0=[1, 2, 3]), r"v0 has 3 values, expected 2"),
    (lambda: CubicSpline([0, 1, 1], [[0], [1], [2]]), r"strictly increasing"),
    (lambda: CubicSpline([0], [[0]]), r"at least 2"),
    (lambda: CubicSpline([0, 1], [[0], [1], [2]]), r"points must have shape \(2, n\)"),
    (lambda: CubicSpline([0, 1], [[0], [np.nan]]), r"points contains non-finite"),
    (lambda: SampledTrajectory([0, 1], [[0], [1]], [[0, 0], [1, 1]]), r"QD must have shape"),
    (lambda: time_scale_factor(np.zeros((3, 2)), np.zeros((3, 1)), 1, 1), r"differs"),
    (lambda: quintic_min_time([1.0], [0.0], [1.0]), r"vmax\[0\] must be > 0"),
])
def test_bad_input_messages(build, message):
    with pytest.raises(ValueError, match=message):
        build()
