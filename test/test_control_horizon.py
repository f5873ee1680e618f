"""The tracker's horizon sampler gives what SampledTrajectory.sample_many gives, bit for bit."""

import numpy as np
import pytest

from dexter_control.horizon import HorizonSampler
from dexter_model.trajectory import SampledTrajectory

RNG = np.random.default_rng(11)
TIMES = np.concatenate([[0.0], np.cumsum(RNG.uniform(0.002, 0.05, 60))])
ROWS = [RNG.uniform(-2.0, 2.0, (TIMES.size, 8)) for _ in range(3)]
OFFSETS = 0.004 * np.arange(10)


@pytest.mark.parametrize("accelerations", [True, False], ids=["sampled accelerations", "Hermite accelerations"])
@pytest.mark.parametrize("start", [0.0, 0.0031, 0.5, TIMES[17], TIMES[-1] - 0.036, TIMES[-1] - 0.01, TIMES[-1],
                                   TIMES[-1] + 0.2, -0.02],
                         ids=["at 0", "inside", "middle", "on a knot", "horizon ends at the end", "across the end",
                              "at the end", "after the end", "across the start"])
def test_horizon_is_sample_many_bit_for_bit(start, accelerations):
    trajectory = SampledTrajectory(TIMES, ROWS[0], ROWS[1], ROWS[2] if accelerations else None)
    ts = start + OFFSETS
    for got, expected in zip(HorizonSampler(trajectory).sample(ts), trajectory.sample_many(ts)):
        np.testing.assert_array_equal(got, expected)


def test_a_non_finite_instant_is_refused_as_sample_many_does():
    trajectory = SampledTrajectory(TIMES, *ROWS)
    with pytest.raises(ValueError, match="finite"):
        HorizonSampler(trajectory).sample(np.array([0.1, np.nan]))
