"""Incremental encoders on the motor side of each joint (seed 001).

``q = theta * 360 / (R k)``: theta in encoder counts, R counts per motor turn,
k the reducer ratio, q in degrees. Positions are quantised to whole counts;
the velocity is estimated from count differences and low-pass filtered.
"""

import numpy as np

from .servo_kernel import KERNEL, doubles


class Encoders:
    """Quantised joint positions and filtered velocity estimates.

    The per-step path (:meth:`read`) works on lists of floats, joint by joint,
    which for eight joints is several times cheaper than numpy.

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
        self.period = float(period)
        self._alpha = float(1.0 - np.exp(-2.0 * np.pi * velocity_cutoff_hz * self.period))
        self._scales = list(zip((1.0 / self.rad_per_count).tolist(), self.rad_per_count.tolist()))
        self._kernel_scales = doubles(self._scales)
        self._counts = None
        self._position = None
        self._velocity = None

    def count(self, q):
        """Encoder counts theta of joint positions ``q`` (rad)."""
        return np.rint(np.asarray(q, dtype=float) * (1.0 / self.rad_per_count))

    def reset(self, q):
        """Start from positions ``q`` (rad) at rest."""
        self._counts = self.count(q).tolist()
        self._position = [c * rad for c, (_, rad) in zip(self._counts, self._scales)]
        self._velocity = [0.0] * len(self._counts)

    def read(self, q):
        """Read the encoders at the true positions ``q`` (rad, a sequence of floats).

        Returns
        -------
        tuple of list
            Measured position (rad) and filtered velocity (rad/s), one float per joint.
        """
        alpha, period = self._alpha, self.period
        if KERNEL is not None:
            self._counts, position, velocity = KERNEL.encoders_read(q, self._position, self._velocity,
                                                                    self._kernel_scales, alpha, period)
            self._position, self._velocity = position, velocity
            return position, velocity
        counts, position, velocity = [], [], []
        for qj, last, v, (per_rad, rad) in zip(q, self._position, self._velocity, self._scales):
            # round() is round-half-to-even, as numpy's rint.
            c = round(qj * per_rad)
            p = c * rad
            counts.append(c)
            position.append(p)
            velocity.append(v + alpha * ((p - last) / period - v))
        self._counts, self._position, self._velocity = counts, position, velocity
        return position, velocity

    def sample(self, q):
        """As :meth:`read`, with numpy arrays in and out."""
        position, velocity = self.read(np.asarray(q, dtype=float).tolist())
        return np.array(position), np.array(velocity)

    @property
    def counts(self):
        """Last encoder counts theta per joint."""
        return np.array(self._counts, dtype=float)

    @property
    def velocity(self):
        """Last filtered velocity, rad/s."""
        return np.array(self._velocity)

    @property
    def position(self):
        """Last measured position, rad."""
        return np.array(self._position)
