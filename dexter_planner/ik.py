"""Inverse kinematics of the Dexter arm (pure numpy, no ROS).

Closed-loop inverse kinematics (CLIK, seeds 000 and 002) on the geometric
Jacobian, iterated to convergence as a damped Newton / Levenberg-Marquardt
scheme::

    dq = dq0 + J^T (J J^T + lambda^2 I)^-1 (e - J dq0)

which is the damped form of ``dq = J+ e + (I - J+ J) dq0``: the first term
drives the task error ``e`` to zero, the second moves the redundant joints in
the null space of the task towards the middle of their ranges.

Tasks (``m`` task rows on ``k`` free joints):

=================  =================================  ====  ====  =========
service            task                                m     k    redundancy
=================  =================================  ====  ====  =========
``move_arm_c``     pose + elbow angle                   7     8    1
(pose only)        pose                                 6     8    2
``move_arm_c7``    pose + elbow angle, J0 fixed         7     7    0
=================  =================================  ====  ====  =========

Task error ``e`` (SI): position error in m (3 rows), rotation vector of
``R_goal R^T`` in rad (3 rows) and, with an elbow task, the elbow angle error
wrapped to (-pi, pi] times the elbow offset ``|v_e|`` (1 row, m). Scaling the
elbow row by ``|v_e|`` turns it into the arc length the elbow travels about
the shoulder-wrist line: it has the scale of the position rows, and it fades
out by itself where the angle is ill-conditioned (the elbow near the
shoulder-wrist line, ``|v_e|`` small). The Newton step is invariant to this
row scaling; only the damping sees it.

Choices (all are constructor arguments of :class:`IKSolver`):

- Tolerances: position 0.001 mm, orientation 0.001 deg (angle of the rotation
  error), elbow 0.001 deg. A solution is reported successful only when all
  three hold and every joint is inside its limits.
- Damping ``lambda^2 = damping^2 + damping_gain |e|^2`` (Levenberg-Marquardt
  with error-dependent damping, after Sugihara 2011; ``damping`` = 1e-4 m,
  ``damping_gain`` = 0.05): larger while the error is large (far from the
  goal), negligible near a solution, so that the last iterations converge
  quadratically. Near a singularity (seed 000) a step comes out large with
  ``|dq| > |e| / epsilon``, which means ``sigma_min(J) < epsilon``; then the
  smallest singular value is measured and the classic damped least squares
  applied, ``lambda^2 += lambda_max^2 (1 - (sigma_min / epsilon)^2)``
  (``epsilon`` = ``lambda_max`` = 0.02). Small steps near a singular solution
  stay undamped so that the iteration still converges onto it. Each step is
  finally limited to ``max_step`` = 0.5 rad per joint.
- Null space criterion (seeds 000/002: ``dq0`` = gradient of a joint-limit
  distance criterion): ``w(q) = -1/2 sum_i max(0, |q_i - mid_i| - (1 - z) h_i)^2``
  (``h_i`` half the range of joint i, ``z`` = ``null_zone`` = 0.2) and
  ``dq0 = null_gain grad w`` (``null_gain`` = 0.25): a joint in the outer 20 %
  of its range is pushed back towards the middle, the others are left alone.
  The classic ``-sum ((q_i - mid_i) / range_i)^2`` pulls every joint towards
  the middle all the time: along a path the redundant joints then drift at
  every sample and warm solves need more iterations (measured), for no gain in
  success. ``dq0`` fades out linearly with the error below ``null_fade`` =
  0.01 so that it does not spoil the last, quadratic iterations.
- Joint limits are hard: every iterate is clamped into the limits, and a joint
  at a limit that the next step would push further out is locked for that
  step (its column removed, the step solved again). A returned ``q`` is always
  inside the limits.
- Start and restarts: the first attempt starts from ``q0`` (warm start: the
  previous solution along a path) or, cold, from the nearest entry of a seed
  library (:class:`SeedLibrary`: FK of 8000 random joint vectors, compared
  with the goal pose and elbow angle using the J0 symmetry; with
  ``library_size=0`` the home pose instead). If it fails, the next
  ``library_seeds`` = 10 library entries are tried, then up to ``restarts`` =
  100 uniform random joint vectors inside the limits, drawn from
  ``numpy.random.default_rng(seed)`` (deterministic). An attempt stops after
  ``max_iterations`` = 60 steps, or when its error has not fallen by 1 %
  (``progress``) for ``patience`` = 4 steps.

Failure reasons (``IKSolution.reason`` starts with one of these words, then
``": "`` and the details; :attr:`IKSolution.category` gives the word):

- ``"unreachable"`` -- the goal is beyond the arm's reach: checked before
  iterating, from the distance between the wrist centre the goal implies
  (origin of DH frame n-1, a point fixed in the end-effector frame) and the
  shoulder centre (on the J0 axis, where the J0 and J1 axes meet on Dexter),
  against the sum of the link lengths in between (1087.6 mm for Dexter; the
  bound is tight: the wrist centre reaches 1087.6 mm).
- ``"joint limits"`` -- a fixed joint value is outside its limits, or the only
  solution found needs a joint outside its limits (the failed solve is run
  once more without the limits to find out; the message names the joint).
- ``"singular"`` -- the iteration ended at a singular configuration without
  reaching the goal (typically a goal at the boundary of the workspace).
- ``"iteration limit"`` -- no attempt converged.

The numerical core is a fused kernel (:class:`FusedKernel`): forward
kinematics (every frame origin and z axis), geometric Jacobian and elbow angle
gradient on plain Python floats, as straight-line code generated when the
solver is built from the model's DH arrays (``a``, ``d``, ``alpha``,
``theta_offset``, ``prismatic``, ``base``, ``tool``, ``elbow_frames``) with
the constants folded (``cos(pi/2)`` = 6e-17 is taken as 0). ``RobotModel``
stays the single source of truth; the tests check the kernel against it.
For Dexter the forward kinematics costs ~2.5 us and the Jacobian with the
elbow row ~4 us where the numpy model spends ~0.2 ms in call overhead; a
whole Newton step is ~25 us, most of it numpy's fixed cost per call (the
small linear solve uses the gufunc behind ``numpy.linalg.solve`` directly).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from dexter_model.kernel import FusedKernel
from dexter_model.pose import pose_to_transform, wrap_angle

__all__ = [
    "REASON_UNREACHABLE",
    "REASON_JOINT_LIMITS",
    "REASON_SINGULAR",
    "REASON_ITERATION_LIMIT",
    "REASONS",
    "IKSolution",
    "IKSolver",
    "FusedKernel",
    "wrap_angle",
]

REASON_UNREACHABLE = "unreachable"
REASON_JOINT_LIMITS = "joint limits"
REASON_SINGULAR = "singular"
REASON_ITERATION_LIMIT = "iteration limit"
REASONS = (REASON_UNREACHABLE, REASON_JOINT_LIMITS, REASON_SINGULAR, REASON_ITERATION_LIMIT)

_PI = math.pi
_array = np.array
_dot = np.dot
try:
    # The gufunc behind numpy.linalg.solve, without its ~3 us of argument checks (the
    # matrices solved here are always small, float64 and positive definite).
    from numpy.linalg import _umath_linalg

    _solve_vector = _umath_linalg.solve1
    if not np.allclose(_solve_vector(np.array([[2.0, 0.0], [0.0, 4.0]]), np.array([1.0, 1.0])), [0.5, 0.25]):
        raise ImportError
except Exception:  # pragma: no cover - other numpy layouts
    _solve_vector = np.linalg.solve
_TWO_PI = 2.0 * math.pi


@dataclass
class IKSolution:
    """Result of an inverse kinematics request.

    Attributes
    ----------
    q : numpy.ndarray
        Joint vector, rad (m for prismatic joints). Always within the joint
        limits; on failure the best configuration found.
    success : bool
        All tolerances met (and joints within limits).
    iterations : int
        Newton steps taken, summed over all attempts.
    position_residual_mm : float
        ``|p_goal - p(q)|``, mm.
    orientation_residual_deg : float
        Angle of ``R_goal R(q)^T``, deg.
    elbow_residual_deg : float
        ``|wrap(elbow_goal - elbow(q))|``, deg; NaN when there is no elbow task.
    reason : str
        ``""`` on success, otherwise one of :data:`REASONS` followed by
        ``": "`` and a human-readable explanation.
    restarts : int
        Attempts after the first one (seed library entries, then random
        restarts); 0 when the first attempt converged.
    elbow_offset_mm : float
        ``|v_e|`` at ``q``, mm (the elbow angle is ill-conditioned when it is
        small); NaN without elbow task.
    """

    q: np.ndarray
    success: bool
    iterations: int
    position_residual_mm: float
    orientation_residual_deg: float
    elbow_residual_deg: float = math.nan
    reason: str = ""
    restarts: int = 0
    elbow_offset_mm: float = field(default=math.nan, repr=False)

    @property
    def category(self):
        """The failure category (one of :data:`REASONS`), ``""`` on success."""
        return self.reason.split(":", 1)[0] if self.reason else ""

    @property
    def q_deg(self):
        """Joint vector in degrees (revolute joints)."""
        return np.degrees(self.q)


def _rotation_error(R, G):
    """Rotation vector and angle of ``R_goal R^T``.

    ``R`` and ``G`` are the current and goal rotations as 9-tuples of columns.
    Uses ``sin(theta) axis = 1/2 sum_k r_k x g_k`` and
    ``cos(theta) = (sum_k r_k . g_k - 1) / 2``; near 180 deg the axis comes
    from the symmetric part instead.
    """
    r0x, r0y, r0z, r1x, r1y, r1z, r2x, r2y, r2z = R
    g0x, g0y, g0z, g1x, g1y, g1z, g2x, g2y, g2z = G
    vx = 0.5 * ((r0y * g0z - r0z * g0y) + (r1y * g1z - r1z * g1y) + (r2y * g2z - r2z * g2y))
    vy = 0.5 * ((r0z * g0x - r0x * g0z) + (r1z * g1x - r1x * g1z) + (r2z * g2x - r2x * g2z))
    vz = 0.5 * ((r0x * g0y - r0y * g0x) + (r1x * g1y - r1y * g1x) + (r2x * g2y - r2y * g2x))
    c = 0.5 * (r0x * g0x + r0y * g0y + r0z * g0z + r1x * g1x + r1y * g1y + r1z * g1z
               + r2x * g2x + r2y * g2y + r2z * g2z - 1.0)
    s = math.sqrt(vx * vx + vy * vy + vz * vz)
    theta = math.atan2(s, c)
    if c > -0.99:
        if s < 1e-300:
            return 0.0, 0.0, 0.0, theta
        f = theta / s
        return vx * f, vy * f, vz * f, theta
    # Near pi: R_err + R_err^T = 2 c I + 2 (1 - c) a a^T.
    Rm = np.array(R).reshape(3, 3).T
    Gm = np.array(G).reshape(3, 3).T
    E = Gm @ Rm.T
    sym = (0.5 * (E + E.T) - c * np.eye(3)) / (1.0 - c)
    i = int(np.argmax(np.diag(sym)))
    axis = sym[:, i] / math.sqrt(max(sym[i, i], 1e-300))
    if axis[0] * vx + axis[1] * vy + axis[2] * vz < 0.0:
        axis = -axis
    return float(axis[0] * theta), float(axis[1] * theta), float(axis[2] * theta), theta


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
            out[:, 0] = (out[:, 0] + (azimuth - self.azimuth[idx]) + math.pi) % (2.0 * math.pi) - math.pi
        return np.clip(out, self.lower, self.upper)


# ---------------------------------------------------------------------------
# Solver
# ---------------------------------------------------------------------------


@dataclass
class _Attempt:
    q: list
    converged: bool
    iterations: int
    position: float  # m
    orientation: float  # rad
    elbow: float  # rad (nan without elbow task)
    offset: float  # m (nan without elbow task)
    merit: float


class IKSolver:
    """Numerical inverse kinematics for a :class:`dexter_model.RobotModel` with an elbow.

    See the module documentation for the method and the reasons behind the
    defaults. Building a solver takes ~0.1-0.2 s (the seed library); build one
    and keep it.

    Parameters
    ----------
    model : dexter_model.RobotModel
        The robot (units SI); it must define elbow frames.
    position_tolerance_mm : float
        Largest accepted position error, mm (default 0.001).
    orientation_tolerance_deg : float
        Largest accepted orientation error (rotation angle), deg (default 0.001).
    elbow_tolerance_deg : float
        Largest accepted elbow angle error, deg (default 0.001).
    max_iterations : int
        Newton steps per attempt (default 60).
    restarts : int
        Random restarts after the first attempt and the library seeds (default 100).
    damping : float
        Constant part of the damping ``lambda``, m (default 1e-4).
    damping_gain : float
        Error-dependent part: ``lambda^2 += damping_gain |e|^2`` (default 0.05).
    singular_epsilon, singular_damping : float
        Damped least squares near singularities (seed 000): when the smallest
        singular value of the task Jacobian is below ``singular_epsilon``,
        ``lambda^2 += singular_damping^2 (1 - (sigma / epsilon)^2)``
        (defaults 0.02 and 0.02).
    singular_step : float
        Steps (rad, largest joint) below this are never damped for singularity
        (default 0.1).
    max_step : float
        Largest change of a joint in one step, rad (default 0.5).
    null_gain : float
        Gain of the joint-limit distance gradient in the null space (default 0.25).
    null_fade : float
        Task error (m, rad) below which the null-space motion fades out
        linearly (default 0.01).
    null_zone : float
        Outer fraction of each joint's half range where the null-space motion
        pushes the joint back (default 0.2).
    patience, progress : int, float
        An attempt stops when its error has not fallen below ``progress``
        times its best for ``patience`` steps (defaults 4 and 0.99).
    seed : int
        Default seed of the random restarts (default 0).
    library_size : int
        Entries of the seed library for cold starts (default 8000; 0: start
        cold solves from the home pose).
    library_seeds : int
        Library entries tried after a failed first attempt (default 10).
    """

    def __init__(
        self,
        model,
        position_tolerance_mm=1e-3,
        orientation_tolerance_deg=1e-3,
        elbow_tolerance_deg=1e-3,
        max_iterations=60,
        restarts=100,
        damping=1e-4,
        damping_gain=0.05,
        singular_epsilon=0.02,
        singular_damping=0.02,
        singular_step=0.1,
        max_step=0.5,
        null_gain=0.25,
        null_fade=0.01,
        null_zone=0.2,
        patience=4,
        progress=0.99,
        seed=0,
        library_size=8000,
        library_seeds=10,
    ):
        if model.elbow_frames is None:
            raise ValueError(f"robot '{model.name}' defines no elbow frames: the IK needs them")
        self.model = model
        self.kernel = FusedKernel(model)
        self.n = model.n
        self.position_tolerance = position_tolerance_mm / 1000.0
        self.orientation_tolerance = math.radians(orientation_tolerance_deg)
        self.elbow_tolerance = math.radians(elbow_tolerance_deg)
        self.max_iterations = int(max_iterations)
        self.restarts = int(restarts)
        self.damping2 = float(damping) ** 2
        self.damping_gain = float(damping_gain)
        self.singular_epsilon = float(singular_epsilon)
        self.singular_damping2 = float(singular_damping) ** 2
        self.singular_step = float(singular_step)
        self.max_step = float(max_step)
        self.null_gain = float(null_gain)
        self.null_fade = float(null_fade)
        self.null_zone = float(null_zone)
        self.patience = int(patience)
        self.progress = float(progress)
        self.seed = seed
        self.lower = [float(v) for v in model.limits.lower]
        self.upper = [float(v) for v in model.limits.upper]
        self.middle = [0.5 * (lo + hi) for lo, hi in zip(self.lower, self.upper)]
        self.null_inner = [(1.0 - self.null_zone) * 0.5 * (hi - lo) for lo, hi in zip(self.lower, self.upper)]
        self.home = [float(v) for v in model.home]
        self._all_joints = list(range(self.n))
        self._free_cache = {}
        self._reach_setup(model)
        self.library_seeds = int(library_seeds)
        self.library = (SeedLibrary(self, size=int(library_size))
                        if library_size else None)

    # --- reach ------------------------------------------------------------

    def _reach_setup(self, model):
        """Shoulder centre, wrist offset in the last frame and the maximum reach."""
        n = self.n
        base = np.asarray(model.base, dtype=float)
        # The shoulder centre: a fixed point on the J0 axis (d of a prismatic J0 varies: take 0).
        d0 = 0.0 if model.prismatic[0] else model.d[0]
        self.shoulder = base[:3, 3] + d0 * base[:3, 2]
        # Last DH row: o_n = o_{n-1} + d_n z_{n-1} + a_n x_n, z_{n-1} = R_n (0, sin a_n, cos a_n).
        self.wrist_in_last = np.array([-model.a[-1], -model.d[-1] * math.sin(model.alpha[-1]),
                                       -model.d[-1] * math.cos(model.alpha[-1])])
        self.tool_inv = np.linalg.inv(model.tool)
        self.wrist_fixed = not model.prismatic[-1]
        # the wrist centre as a point fixed in the end-effector frame
        self.wrist_in_goal = tuple(float(v) for v in self.tool_inv[:3, :3] @ self.wrist_in_last + self.tool_inv[:3, 3])
        self.shoulder_xyz = tuple(float(v) for v in self.shoulder)
        # Link lengths from frame 1 to frame n-1 (plus the J0 link's a), prismatic at their max.
        reach = abs(model.a[0])
        for i in range(1, n - 1):
            d = model.d[i]
            if model.prismatic[i]:
                d = max(abs(model.limits.lower[i] + d), abs(model.limits.upper[i] + d))
            reach += math.hypot(model.a[i], d)
        self.max_reach = reach

    def wrist_point(self, T_goal):
        """Wrist centre (origin of DH frame n-1) implied by an end-effector pose, same frame."""
        Tn = np.asarray(T_goal, dtype=float) @ self.tool_inv
        return Tn[:3, 3] + Tn[:3, :3] @ self.wrist_in_last

    def wrist_distance(self, T_goal):
        """Distance (m) from the shoulder centre to the wrist centre the goal implies."""
        return float(np.linalg.norm(self.wrist_point(T_goal) - self.shoulder))

    # --- public API -------------------------------------------------------

    def solve(self, T_goal, elbow=None, q0=None, fixed=None, j0=None, restarts=None, seed=None,
              max_iterations=None):
        """Joint vector that puts the end effector at ``T_goal``.

        Parameters
        ----------
        T_goal : array_like
            4x4 goal transform of the end effector, metres.
        elbow : float, optional
            Goal elbow angle, rad. ``None``: pose-only task.
        q0 : array_like, optional
            Start configuration (warm start), rad; default the home pose.
            Clamped into the limits; fixed joints take their fixed values.
        fixed : dict, optional
            ``{joint index: value}`` of joints that keep the given value
            (rad) and take no part in the solve, e.g. ``{0: j0}``.
        j0 : float, optional
            Shorthand for ``fixed={0: j0}`` (the ``move_arm_c7`` task).
        restarts : int, optional
            Random restarts after a failed first attempt (default: the
            solver's ``restarts``).
        seed : int, optional
            Seed of the restarts (default: the solver's ``seed``).
        max_iterations : int, optional
            Newton steps per attempt (default: the solver's).

        Returns
        -------
        IKSolution
        """
        n = self.n
        lower, upper = self.lower, self.upper
        if fixed or j0 is not None:
            fixed = {int(i): float(v) for i, v in (fixed or {}).items()}
            if j0 is not None:
                fixed[0] = float(j0)
        else:
            fixed = {}
        if q0 is None:
            q = list(self.home)
        else:
            q = q0.tolist() if isinstance(q0, np.ndarray) else [float(v) for v in q0]
            if len(q) != n or not math.isfinite(sum(q)):
                raise ValueError(f"q0 needs {n} finite values")
            q = [lo if v < lo else (hi if v > hi else v) for v, lo, hi in zip(q, lower, upper)]
        rows = T_goal.tolist() if isinstance(T_goal, np.ndarray) else [list(map(float, r)) for r in T_goal]
        if len(rows) != 4 or any(len(r) != 4 for r in rows) or not math.isfinite(sum(map(sum, rows))):
            raise ValueError("T_goal must be a finite 4x4 transform")
        has_elbow = elbow is not None
        elbow = float(elbow) if has_elbow else 0.0
        if not math.isfinite(elbow) or not math.isfinite(sum(fixed.values())):
            raise ValueError("the elbow angle and the fixed joint values must be finite")
        (r00, r01, r02, px), (r10, r11, r12, py), (r20, r21, r22, pz) = rows[0], rows[1], rows[2]
        goal = ((r00, r10, r20, r01, r11, r21, r02, r12, r22), (px, py, pz))
        for i, v in fixed.items():
            q[i] = v
        bad = [i for i, v in fixed.items() if not lower[i] <= v <= upper[i]]
        if bad:
            reason = REASON_JOINT_LIMITS + ": " + "; ".join(self._limit_text(i, fixed[i]) for i in bad)
            return self._result(self._attempt_at(q, goal, has_elbow, elbow), False, 0, 0, reason, clamp=True)
        # Fast failure for goals beyond the reach (wrist centre W = p + R c).
        cx, cy, cz = self.wrist_in_goal
        sx, sy, sz = self.shoulder_xyz
        wx = px + r00 * cx + r01 * cy + r02 * cz - sx
        wy = py + r10 * cx + r11 * cy + r12 * cz - sy
        wz = pz + r20 * cx + r21 * cy + r22 * cz - sz
        distance = math.sqrt(wx * wx + wy * wy + wz * wz)
        if self.wrist_fixed and distance > self.max_reach * (1.0 + 1e-9):
            reason = (f"{REASON_UNREACHABLE}: the wrist centre would be {distance * 1000.0:.1f} mm from the "
                      f"shoulder, beyond the maximum reach of {self.max_reach * 1000.0:.1f} mm")
            return self._result(self._attempt_at(q, goal, has_elbow, elbow), False, 0, 0, reason)
        if fixed:
            key = tuple(sorted(fixed))
            free = self._free_cache.get(key)
            if free is None:
                free = self._free_cache[key] = [i for i in range(n) if i not in fixed]
        else:
            free = self._all_joints
        iters = self.max_iterations if max_iterations is None else int(max_iterations)
        library = self.library
        if not free:  # every joint fixed: only check the goal
            attempt = self._iterate(q, goal, free, has_elbow, elbow, 0)
            if attempt.converged:
                return self._result(attempt, True, 0, 0, "")
            return self._result(attempt, False, 0, 0, f"{REASON_UNREACHABLE}: every joint is fixed and the "
                                f"goal is {attempt.position * 1000.0:.3f} mm / "
                                f"{math.degrees(attempt.orientation):.3f} deg away")
        if q0 is None and library is not None:
            q = self._library_starts(rows, has_elbow, elbow, fixed, 1)[0]
        attempt = self._iterate(q, goal, free, has_elbow, elbow, iters)
        total = attempt.iterations
        if attempt.converged:
            return self._result(attempt, True, total, 0, "")
        best = attempt
        # Restarts: the next library entries, then uniform random joint vectors.
        starts = []
        if library is not None and self.library_seeds > 0:
            first = 1 if q0 is None else 0
            starts = self._library_starts(rows, has_elbow, elbow, fixed, first + self.library_seeds)[first:]
        n_restarts = self.restarts if restarts is None else int(restarts)
        rng = None
        used = 0
        for r in range(len(starts) + n_restarts):
            used += 1
            if r < len(starts):
                start = starts[r]
            else:
                if rng is None:
                    rng = np.random.default_rng(self.seed if seed is None else seed)
                start = rng.uniform(self.model.limits.lower, self.model.limits.upper).tolist()
                for i, v in fixed.items():
                    start[i] = v
            attempt = self._iterate(start, goal, free, has_elbow, elbow, iters)
            total += attempt.iterations
            if attempt.converged:
                return self._result(attempt, True, total, used, "")
            if attempt.merit < best.merit:
                best = attempt
        return self._failure(best, goal, free, has_elbow, elbow, iters, total, used)

    def solve_pose(self, p, elbow_deg=None, j0_deg=None, q0_deg=None, **kwargs):
        """:meth:`solve` in Dexter units.

        Parameters
        ----------
        p : array_like
            Pose ``[x y z phi theta psi]``: mm and Z-Y-Z Euler degrees.
        elbow_deg : float, optional
            Elbow angle, deg (``None``: pose-only task).
        j0_deg : float, optional
            Fixed J0, deg (the ``move_arm_c7`` task).
        q0_deg : array_like, optional
            Start configuration, deg.
        **kwargs
            Passed to :meth:`solve` (``restarts``, ``seed``, ...).

        Returns
        -------
        IKSolution
            ``q`` in rad as always (``solution.q_deg`` in degrees).
        """
        T = pose_to_transform(p)
        return self.solve(
            T,
            elbow=None if elbow_deg is None else math.radians(elbow_deg),
            q0=None if q0_deg is None else self.model.from_user(q0_deg),
            j0=None if j0_deg is None else math.radians(j0_deg),
            **kwargs,
        )

    # --- internals ----------------------------------------------------------

    def _library_starts(self, T_goal, has_elbow, elbow, fixed, count):
        """Start vectors (lists) from the seed library, fixed joints applied."""
        j0 = fixed.get(0) if list(fixed) == [0] else None
        rows = self.library.nearest(T_goal, elbow if has_elbow else None, j0, count).tolist()
        for row in rows:
            for i, v in fixed.items():
                row[i] = v
        return rows

    def _limit_text(self, i, value):
        name = self.model.joint_names[i]
        return (f"{name} = {math.degrees(value):.3f} deg is outside its limits "
                f"[{math.degrees(self.lower[i]):.1f}, {math.degrees(self.upper[i]):.1f}] deg")

    def _attempt_at(self, q, goal, has_elbow, elbow):
        """Residuals of ``q`` itself (for results of requests that were not iterated)."""
        attempt = self._iterate(list(q), goal, self._all_joints, has_elbow, elbow, 0)
        attempt.merit = math.inf
        return attempt

    def _iterate(self, q, goal, free, has_elbow, elbow, max_iterations, clamp=True):
        """One damped Newton attempt from ``q`` (a list, modified in place).

        Returns an :class:`_Attempt` with the residuals at the final ``q``.
        """
        kernel = self.kernel
        frames, elbow_terms = kernel.frames, kernel.elbow_terms
        jacobian_all, jacobian_elbow = kernel.jacobian_all, getattr(kernel, "jacobian_elbow", None)
        all_free = len(free) == self.n
        lower, upper, middle, inner = self.lower, self.upper, self.middle, self.null_inner
        tol_p2, tol_o, tol_e = self.position_tolerance ** 2, self.orientation_tolerance, self.elbow_tolerance
        damping2, gain = self.damping2, self.damping_gain
        max_step, null_gain, null_fade = self.max_step, self.null_gain, self.null_fade
        patience, progress = self.patience, self.progress
        step = self._step
        G, (gx, gy, gz) = goal
        k = len(free)
        use_null = k > (7 if has_elbow else 6) and null_gain > 0.0
        array = np.array
        best_merit = math.inf
        since_best = 0
        it = 0
        de = offset = math.nan
        at_limit = clamp and any(q[j] <= lower[j] or q[j] >= upper[j] for j in free)
        while True:
            O, Z, R, p = frames(q)
            ex, ey, ez = gx - p[0], gy - p[1], gz - p[2]
            rx, ry, rz, theta = _rotation_error(R, G)
            pos2 = ex * ex + ey * ey + ez * ez
            if has_elbow:
                angle, offset, gS, gE, gW = elbow_terms(O)
                de = math.fmod(elbow - angle + _PI, _TWO_PI)
                de = de - _PI if de > 0.0 else de + _PI
                ee = offset * de
                merit = pos2 + theta * theta + ee * ee
                converged = pos2 <= tol_p2 and theta <= tol_o and -tol_e <= de <= tol_e
            else:
                merit = pos2 + theta * theta
                converged = pos2 <= tol_p2 and theta <= tol_o
            if converged or it >= max_iterations:
                break
            if merit < best_merit * progress:
                best_merit = merit
                since_best = 0
            else:
                since_best += 1
                if since_best >= patience:
                    break
            it += 1
            if has_elbow:
                cols = jacobian_elbow(O, Z, p, gS, gE, gW, offset)
                e = array((ex, ey, ez, rx, ry, rz, ee))
            else:
                cols = jacobian_all(O, Z, p)
                e = array((ex, ey, ez, rx, ry, rz))
            Jt = array(cols if all_free else [cols[j] for j in free])  # k x m
            lam2 = damping2 + gain * merit
            z = None
            if use_null:
                # Gradient of w(q) = -1/2 sum max(0, |q - mid| - inner)^2: pushes joints that
                # are in the outer zone of their range back towards the middle.
                scale = math.sqrt(merit) / null_fade
                scale = null_gain * (scale if scale < 1.0 else 1.0)
                for idx, j in enumerate(free):
                    off = q[j] - middle[j]
                    if off > inner[j]:
                        if z is None:
                            z = [0.0] * k
                        z[idx] = scale * (inner[j] - off)
                    elif off < -inner[j]:
                        if z is None:
                            z = [0.0] * k
                        z[idx] = scale * (-inner[j] - off)
            dq = step(Jt, e, z, lam2, merit)
            if at_limit:
                # Joints at a limit that the step pushes further out: lock them, solve again.
                locked = [idx for idx, j in enumerate(free)
                          if (dq[idx] < 0.0 and q[j] <= lower[j]) or (dq[idx] > 0.0 and q[j] >= upper[j])]
                if locked and len(locked) < k:
                    Jt[locked] = 0.0
                    if z is not None:
                        for idx in locked:
                            z[idx] = 0.0
                    dq = step(Jt, e, z, lam2, merit)
                    for idx in locked:
                        dq[idx] = 0.0
            peak = max(map(abs, dq))
            if peak > max_step:
                f = max_step / peak
                dq = [v * f for v in dq]
            if clamp:
                at_limit = False
                for j, d in zip(free, dq):
                    v = q[j] + d
                    if v <= lower[j]:
                        v = lower[j]
                        at_limit = True
                    elif v >= upper[j]:
                        v = upper[j]
                        at_limit = True
                    q[j] = v
            else:
                for j, d in zip(free, dq):
                    q[j] += d
        pos = math.sqrt(pos2)
        if has_elbow:
            return _Attempt(q, converged, it, pos, theta, abs(de), offset, merit)
        return _Attempt(q, converged, it, pos, theta, math.nan, math.nan, merit)

    def _step(self, Jt, e, z, lam2, merit):
        """Damped least-squares step ``z + J^T (J J^T + lambda^2 I)^-1 (e - J z)`` (list).

        ``Jt`` is the transposed task Jacobian (k x m), ``e`` the task error,
        ``z`` the null-space joint motion (list or None).
        """
        m = Jt.shape[1]
        rhs = e - _dot(_array(z), Jt) if z is not None else e
        A = _dot(Jt.T, Jt)
        A.flat[:: m + 1] += lam2
        dq = _dot(Jt, _solve_vector(A, rhs)).tolist()
        peak = max(map(abs, dq))
        if not peak <= self.singular_step or peak * self.singular_epsilon > math.sqrt(merit):
            if not peak <= self.singular_step:  # also NaN
                # A large step with |dq| > |e| / epsilon means sigma_min < epsilon: damped least
                # squares (seed 000). Small steps near a singular solution stay undamped so that
                # the iteration still converges onto it.
                A = _dot(Jt.T, Jt)
                smin2 = max(float(np.linalg.eigvalsh(A)[0]), 0.0)
                eps2 = self.singular_epsilon ** 2
                extra = self.singular_damping2 * (1.0 - smin2 / eps2) if smin2 < eps2 else 0.0
                A.flat[:: m + 1] += lam2 + extra + 1e-12
                dq = _dot(Jt, np.linalg.solve(A, rhs)).tolist()
        if z is not None:
            dq = [a + b for a, b in zip(dq, z)]
        return dq

    def _failure(self, best, goal, free, has_elbow, elbow, iters, total, used):
        """Classify a failed solve and build its result."""
        # Would the goal be reached without the joint limits?
        free_q = list(best.q)
        loose = self._iterate(free_q, goal, free, has_elbow, elbow, iters, clamp=False)
        if loose.converged:
            outside = [i for i in range(self.n) if not self.lower[i] <= loose.q[i] <= self.upper[i]]
            if not outside:  # found a solution after all
                return self._result(loose, True, total + loose.iterations, used, "")
            details = "; ".join(self._limit_text(i, loose.q[i]) for i in outside)
            reason = f"{REASON_JOINT_LIMITS}: the solution found needs {details}"
            return self._result(best, False, total, used, reason)
        sigma = self._sigma_min(best.q, free, has_elbow)
        if sigma < self.singular_epsilon:
            reason = (f"{REASON_SINGULAR}: stopped at a singular configuration "
                      f"(smallest singular value {sigma:.2g}) "
                      f"{best.position * 1000.0:.3f} mm / {math.degrees(best.orientation):.3f} deg from the goal")
        else:
            reason = (f"{REASON_ITERATION_LIMIT}: no convergence in {1 + used} attempts; best "
                      f"{best.position * 1000.0:.3f} mm / {math.degrees(best.orientation):.3f} deg from the goal")
        return self._result(best, False, total, used, reason)

    def _sigma_min(self, q, free, has_elbow):
        """Smallest singular value of the (weighted) task Jacobian at ``q``."""
        O, Z, _, p = self.kernel.frames(q)
        cols = self.kernel.jacobian_columns(O, Z, p, free)
        if has_elbow:
            _, offset, gS, gE, gW = self.kernel.elbow_terms(O)
            grad = self.kernel.elbow_gradient(O, Z, gS, gE, gW)
            for c, j in zip(cols, free):
                c.append(offset * grad[j])
        return float(np.linalg.svd(np.array(cols), compute_uv=False)[-1])

    def _result(self, attempt, success, iterations, restarts, reason, clamp=False):
        q = np.array(attempt.q, dtype=float)
        if clamp:
            q = np.clip(q, self.model.limits.lower, self.model.limits.upper)
        return IKSolution(
            q=q,
            success=success,
            iterations=iterations,
            position_residual_mm=attempt.position * 1000.0,
            orientation_residual_deg=math.degrees(attempt.orientation),
            elbow_residual_deg=math.degrees(attempt.elbow),
            reason=reason,
            restarts=restarts,
            elbow_offset_mm=attempt.offset * 1000.0,
        )
