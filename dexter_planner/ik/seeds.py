"""Seed library of the inverse kinematics: start configurations for cold solves.

Pure numpy. The library is built once per solver (FK of a few thousand random
joint vectors, ~0.1-0.2 s) and answers a query with one small matrix product.
"""

from __future__ import annotations

import math

import numpy as np

from dexter_model.pose import wrap_angle

__all__ = ["SeedLibrary"]


class SeedLibrary:
    """Start configurations for cold solves: FK of random joint vectors, nearest first.

    ``size`` joint vectors are drawn uniformly inside the joint limits (shrunk
    by ``margin`` of each range) from a fixed seed; those with an elbow offset
    ``|v_e|`` below ``min_offset`` are dropped. A cold solve starts from the
    entries whose end-effector pose (and elbow angle) are nearest to the goal
    in the metric ``|dp|^2 / L^2 + w_R |R - R_goal|_F^2 + w_e |dE|^2``
    (``dE`` the difference of ``(cos, sin)`` of the elbow angles).

    Two symmetries of the arm make the library count for more than its size:

    - with J0 free, J0 turns the whole arm about the J0 axis: poses are
      compared after a rotation about that axis that brings the wrist centre
      (origin of DH frame n-1) to azimuth 0, and the seed's J0 is shifted by
      the azimuth difference;
    - with J0 fixed, poses are compared in DH frame 1 (after J0), where they
      do not depend on J0.

    The elbow angle does not change under a rotation about the base z axis
    (the J0 axis of Dexter). Pure numpy: a query is one small matrix product.
    (Features that leave the last joint free, matched afterwards, were tried
    and found worse.)
    """

    def __init__(self, solver, size=8000, seed=20240601, margin=0.05, min_offset=0.03,
                 length=0.25, rotation_weight=0.5, elbow_weight=1.0):
        kernel = solver.kernel
        n = kernel.n
        lower = np.asarray(solver.lower, dtype=float)
        upper = np.asarray(solver.upper, dtype=float)
        span = upper - lower
        rng = np.random.default_rng(seed)
        self.kernel = kernel
        self.lower, self.upper = lower, upper
        self.tool_inv = solver.tool_inv
        self.tool = np.linalg.inv(solver.tool_inv)
        self.wrist_in_last = solver.wrist_in_last
        B = np.eye(4)
        B[:3, 0], B[:3, 1], B[:3, 2], B[:3, 3] = kernel.base
        self.base_inv = np.linalg.inv(B)
        self.scale = np.array([1.0 / length] * 3 + [math.sqrt(rotation_weight)] * 9 + [math.sqrt(elbow_weight)] * 2)
        qs, Ts, elbows = [], [], []
        drawn = 0
        while len(qs) < size and drawn < 20 * size:
            batch = rng.uniform(lower + margin * span, upper - margin * span, size=(size, n))
            drawn += size
            for q in batch.tolist():
                O, _, R, p = kernel.frames(q)
                angle, offset = kernel.elbow_terms(O)[:2]
                if offset < min_offset:
                    continue
                T = np.eye(4)
                T[:3, :3] = np.array(R).reshape(3, 3).T
                T[:3, 3] = p
                qs.append(q)
                Ts.append(T)
                elbows.append((math.cos(angle), math.sin(angle)))
                if len(qs) == size:
                    break
        self.q = np.array(qs)
        E = np.array(elbows)
        T0 = self.base_inv @ np.array(Ts)  # end effector in frame 0
        canon, self.azimuth = self._canonical(T0)
        F1 = np.linalg.inv(np.array([kernel.frame1_local(v) for v in self.q[:, 0]])) @ T0
        canon_f = self._features(canon, E)
        frame1_f = self._features(F1, E)
        # Query matrices: score = g @ M with g the goal's unscaled features and a trailing 1;
        # M = [-2 scale F^T ; |F|^2], stored transposed in float32 (one fast vector-matrix
        # product per query; float32 is plenty to rank the candidates).
        self._matrices = {}
        for key, F in (("canon", canon_f), ("frame1", frame1_f)):
            for suffix, cols in (("", 14), ("_pose", 12)):
                Fk = F[:, :cols]
                M = np.vstack([-2.0 * (Fk * self.scale[:cols]).T, np.einsum("ij,ij->i", Fk, Fk)[None]])
                self._matrices[key + suffix] = np.ascontiguousarray(M, dtype=np.float32)
        self.base_identity = bool(np.array_equal(self.base_inv, np.eye(4)))
        c = solver.wrist_in_goal
        self.wrist_c = (float(c[0]), float(c[1]), float(c[2]))

    def _canonical(self, T0):
        """End-effector poses (k, 4, 4) in frame 0 turned about z0 to put the wrist at azimuth 0."""
        Tn = T0 @ self.tool_inv
        W = Tn[:, :3, 3] + Tn[:, :3, :3] @ self.wrist_in_last
        azimuth = np.arctan2(W[:, 1], W[:, 0])
        c, s = np.cos(azimuth), np.sin(azimuth)
        Rz = np.zeros((len(azimuth), 4, 4))
        Rz[:, 0, 0] = c
        Rz[:, 0, 1] = s
        Rz[:, 1, 0] = -s
        Rz[:, 1, 1] = c
        Rz[:, 2, 2] = 1.0
        Rz[:, 3, 3] = 1.0
        return Rz @ T0, azimuth

    def _features(self, T, E):
        """Scaled features ``[p, R (row-major), cos e, sin e]`` of poses (k, 4, 4)."""
        return np.hstack([T[:, :3, 3], T[:, :3, :3].reshape(-1, 9), E]) * self.scale

    def nearest(self, T_goal, elbow=None, j0=None, count=1):
        """Joint vectors of the ``count`` entries nearest to the goal, nearest first.

        Parameters
        ----------
        T_goal : numpy.ndarray or list
            Goal transform (base frame), 4x4 (array or nested lists).
        elbow : float, optional
            Goal elbow angle, rad (``None``: pose only).
        j0 : float, optional
            Fixed J0 (compare in frame 1); the returned vectors carry it.
        count : int
            How many entries.

        Returns
        -------
        numpy.ndarray
            Shape (count, n), inside the joint limits.
        """
        if isinstance(T_goal, np.ndarray) or not self.base_identity:
            T = np.asarray(T_goal, dtype=float)
            T_goal = (T if self.base_identity else self.base_inv @ T).tolist()
        (r00, r01, r02, px), (r10, r11, r12, py), (r20, r21, r22, pz) = T_goal[:3]
        if j0 is None:
            cx, cy, cz = self.wrist_c
            azimuth = math.atan2(py + r10 * cx + r11 * cy + r12 * cz, px + r00 * cx + r01 * cy + r02 * cz)
            c, s = math.cos(azimuth), math.sin(azimuth)
            feats = [c * px + s * py, c * py - s * px, pz,
                     c * r00 + s * r10, c * r01 + s * r11, c * r02 + s * r12,
                     c * r10 - s * r00, c * r11 - s * r01, c * r12 - s * r02,
                     r20, r21, r22]
            key = "canon"
        else:
            # T1 = A1(j0)^-1 T: R1^T (R, p - p1)
            A = self.kernel.frame1_local(j0).tolist()
            (a00, a01, a02, ax), (a10, a11, a12, ay), (a20, a21, a22, az) = A[:3]
            dx, dy, dz = px - ax, py - ay, pz - az
            feats = [a00 * dx + a10 * dy + a20 * dz, a01 * dx + a11 * dy + a21 * dz, a02 * dx + a12 * dy + a22 * dz,
                     a00 * r00 + a10 * r10 + a20 * r20, a00 * r01 + a10 * r11 + a20 * r21, a00 * r02 + a10 * r12 + a20 * r22,
                     a01 * r00 + a11 * r10 + a21 * r20, a01 * r01 + a11 * r11 + a21 * r21, a01 * r02 + a11 * r12 + a21 * r22,
                     a02 * r00 + a12 * r10 + a22 * r20, a02 * r01 + a12 * r11 + a22 * r21, a02 * r02 + a12 * r12 + a22 * r22]
            key = "frame1"
        if elbow is None:
            key += "_pose"
        else:
            feats += [math.cos(elbow), math.sin(elbow)]
        feats.append(1.0)
        score = np.array(feats, dtype=np.float32) @ self._matrices[key]
        if count <= 1:
            idx = [int(score.argmin())]
        else:
            count = min(count, len(score))
            part = np.argpartition(score, count - 1)[:count]
            idx = part[np.argsort(score[part])].tolist()
        out = self.q[idx]
        if j0 is not None:
            out[:, 0] = j0
        else:
            out[:, 0] = [wrap_angle(v) for v in (out[:, 0] + (azimuth - self.azimuth[idx])).tolist()]
        return np.clip(out, self.lower, self.upper)
