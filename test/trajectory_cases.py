"""Shared cases and checks of the trajectory tests."""

import numpy as np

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
