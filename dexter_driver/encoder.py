"""Incremental encoders on the motor side of each joint (seed 001).

``q = theta * 360 / (R k)``: theta in encoder counts, R counts per motor turn,
k the reducer ratio, q in degrees. Positions are quantised to whole counts;
the velocity is estimated from count differences and low-pass filtered.
"""

import numpy as np


class Encoders:
    """Quantised joint positions and filtered velocity estimates.

    Parameters
    ----------
    resolution : array_like
        R, counts per motor turn, per joint.
    reduction : array_like
        k, reducer ratio (motor turns per joint turn), per joint.
    period : float
        Sampling period, s.
    velocity_cutoff_hz : float
        Cut-off of the first-order velocity filter, Hz.
    """

    def __init__(self, resolution, reduction, period, velocity_cutoff_hz):
        resolution = np.asarray(resolution, dtype=float)
        reduction = np.asarray(reduction, dtype=float)
        if np.any(resolution <= 0) or np.any(reduction <= 0):
            raise ValueError("encoder resolution R and reducer ratio k must be > 0")
        self.rad_per_count = 2.0 * np.pi / (resolution * reduction)
        self._counts_per_rad = 1.0 / self.rad_per_count
        self.period = float(period)
        self._alpha = 1.0 - np.exp(-2.0 * np.pi * velocity_cutoff_hz * self.period)
        self.counts = None
        self.velocity = None

    def count(self, q):
        """Encoder counts theta of joint positions ``q`` (rad)."""
        return np.rint(q * self._counts_per_rad)

    def reset(self, q):
        """Start from positions ``q`` (rad) at rest."""
        self.counts = self.count(q)
        self.velocity = np.zeros_like(self.counts)

    def sample(self, q):
        """Read the encoders at the true positions ``q`` (rad).

        Returns
        -------
        tuple of numpy.ndarray
            Measured position (rad) and filtered velocity (rad/s).
        """
        counts = self.count(q)
        position = counts * self.rad_per_count
        raw_velocity = (position - self.counts * self.rad_per_count) / self.period
        self.velocity = self.velocity + self._alpha * (raw_velocity - self.velocity)
        self.counts = counts
        return position, self.velocity

    @property
    def position(self):
        """Last measured position, rad."""
        return self.counts * self.rad_per_count
