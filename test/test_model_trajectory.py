"""The one cubic Hermite of the suite (dexter_model.trajectory): end conditions and exactness on cubics."""

import numpy as np
import pytest

from dexter_model.trajectory import SampledTrajectory, hermite, hermite_point


def cubic(t, c):
    """A cubic c0 + c1 t + c2 t^2 + c3 t^3 per column, its derivative."""
    return (c[0] + t * (c[1] + t * (c[2] + t * c[3])), c[1] + t * (2 * c[2] + 3 * t * c[3]))


@pytest.mark.parametrize("seed", range(5))
def test_hermite_reproduces_any_cubic_from_its_end_values(seed):
    rng = np.random.default_rng(seed)
    c = rng.normal(size=(4, 3))
    h = rng.uniform(0.001, 2.0)
    (qa, va), (qb, vb) = cubic(0.0, c), cubic(h, c)
    u = np.linspace(0.0, h, 17)
    m = u.size
    q, qd, qdd = hermite(u, np.full(m, h), np.tile(qa, (m, 1)), np.tile(qb, (m, 1)), np.tile(va, (m, 1)),
                         np.tile(vb, (m, 1)))
    expected_q, expected_qd = cubic(u[:, None], c)
    np.testing.assert_allclose(q, expected_q, atol=1e-10)
    np.testing.assert_allclose(qd, expected_qd, atol=1e-9)
    np.testing.assert_allclose(qdd, 2 * c[2] + 6 * c[3] * u[:, None], atol=1e-8)
    for uk, qk, qdk in zip(u, q, qd):
        position, velocity = hermite_point(uk / h, h, qa.tolist(), va.tolist(), qb.tolist(), vb.tolist())
        np.testing.assert_allclose(position, qk, atol=1e-12)
        np.testing.assert_allclose(velocity, qdk, atol=1e-9)


def test_hermite_point_meets_the_end_conditions_exactly():
    p0, v0, p1, v1 = [0.3, -1.0], [2.0, 0.5], [1.1, 4.0], [-1.0, 0.0]
    assert hermite_point(0.0, 0.25, p0, v0, p1, v1) == (p0, v0)
    position, velocity = hermite_point(1.0, 0.25, p0, v0, p1, v1)
    np.testing.assert_allclose(position, p1, atol=1e-15)
    np.testing.assert_allclose(velocity, v1, atol=1e-12)


def test_sampled_trajectory_refuses_bad_samples():
    with pytest.raises(ValueError, match="strictly increasing"):
        SampledTrajectory([0.0, 0.0], np.zeros((2, 1)), np.zeros((2, 1)))
    with pytest.raises(ValueError, match="non-finite"):
        SampledTrajectory([0.0, 1.0], [[0.0], [np.nan]], np.zeros((2, 1)))
