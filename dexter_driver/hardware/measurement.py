"""One reading of the servo core: the encoder values the driver reports, and apart the true link state."""

import numpy as np


class Measurement:
    """What the driver reports: encoder values; and, apart, the true link state (ground truth).

    Made every control period from lists of floats; the numpy arrays are built
    on first use (most readings are never looked at) and are read-only, since
    one reading is shared by every thread that asks for it.

    Attributes
    ----------
    time : float
        Simulated time of the reading, s.
    stamp_ns : int
        The same time in integer nanoseconds.
    position, velocity, effort : numpy.ndarray
        rad, rad/s and applied torque N m, per joint.
    values : tuple of list
        The same three as lists of floats.
    truth : tuple of list or None
        True link angles (rad) and rates (rad/s) of the simulation at the same instant, lists of
        floats: ground truth, for the ``ground_truth/*`` topics and the benchmarks only (the real arm
        has no sensor on its links). None where not known (e.g. before the first step).
    """

    __slots__ = ("time", "stamp_ns", "values", "truth", "_arrays")

    def __init__(self, time, stamp_ns, position, velocity, effort, truth=None):
        self.time = time
        self.stamp_ns = stamp_ns
        self.values = (position, velocity, effort)  # fresh lists from the servo step, never changed after
        self.truth = truth
        self._arrays = None

    def _array(self, index):
        arrays = self._arrays
        if arrays is None:
            arrays = tuple(np.array(v, dtype=float) for v in self.values)
            for a in arrays:
                a.flags.writeable = False
            self._arrays = arrays
        return arrays[index]

    @property
    def position(self):
        return self._array(0)

    @property
    def velocity(self):
        return self._array(1)

    @property
    def effort(self):
        return self._array(2)

    @property
    def true_position(self):
        """True link angles, rad (a new array; None when not known)."""
        return None if self.truth is None else np.array(self.truth[0], dtype=float)

    @property
    def true_velocity(self):
        """True link rates, rad/s (a new array; None when not known)."""
        return None if self.truth is None else np.array(self.truth[1], dtype=float)

    def __repr__(self):
        return f"Measurement(time={self.time}, position={self.values[0]})"
