"""The tracker's reference horizon: a sampled trajectory evaluated at a few instants per state, cheaply.

:meth:`SampledTrajectory.sample_many` builds the cubic Hermite coefficients of
every sample's segment anew on each call, behind its checks and masks: some
90 us for the ten instants of a command's horizon, most of the tracker's work
per state. The coefficients depend on the segment only, so this sampler makes
them once per motion, with the same expressions on whole rows (elementwise
IEEE arithmetic: the same bits), and evaluates the horizon with the same
polynomial; instants outside the trajectory go to ``sample_many`` itself.
``test/test_control_horizon.py`` checks the results are those of
``sample_many``, bit for bit.
"""

import numpy as np

from dexter_model.trajectory import segment_index


class HorizonSampler:
    """Positions, velocities and accelerations of a :class:`~dexter_model.trajectory.SampledTrajectory`.

    Parameters
    ----------
    trajectory : dexter_model.trajectory.SampledTrajectory
        The trajectory (its knots, sampled rows and duration are read, not changed).
    """

    def __init__(self, trajectory):
        self.trajectory = trajectory
        knots, Q, QD = trajectory.knots, trajectory.Q, trajectory.QD
        self.knots = knots
        self.duration = trajectory.duration
        h = (knots[1:] - knots[:-1])[:, None]
        d = Q[1:] - Q[:-1]
        va, vb = QD[:-1], QD[1:]
        # dexter_model.trajectory.hermite's coefficients, once per segment instead of once per sample
        self.c2 = (3.0 * d - (2.0 * va + vb) * h) / (h * h)
        self.c3 = ((va + vb) * h - 2.0 * d) / (h * h * h)
        self.h = h[:, 0]

    def sample(self, ts):
        """``(Q, QD, QDD)``, each (m, n), at the increasing instants ``ts`` (s of trajectory time, shape (m,))."""
        if not (ts[0] >= 0.0 and ts[-1] <= self.duration and self.duration > 0.0):
            return self.trajectory.sample_many(ts)
        trajectory = self.trajectory
        i = segment_index(self.knots, ts)
        u = ts - self.knots[i]
        c2, c3 = self.c2[i], self.c3[i]
        va = trajectory.QD[i]
        uc = u[:, None]
        q = trajectory.Q[i] + uc * (va + uc * (c2 + uc * c3))
        qd = va + uc * (2.0 * c2 + 3.0 * c3 * uc)
        if trajectory.QDD is None:
            qdd = 2.0 * c2 + 6.0 * c3 * uc
        else:
            w = (u / self.h[i])[:, None]
            qdd = (1.0 - w) * trajectory.QDD[i] + w * trajectory.QDD[i + 1]
        return q, qd, qdd
