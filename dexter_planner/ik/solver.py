"""The inverse kinematics solver: requests, starts and restarts (pure numpy, no ROS)."""

from __future__ import annotations

import math

import numpy as np

from dexter_model.kernel import FusedKernel
from dexter_model.pose import pose_to_transform

from .failure import Reach, classify_failure, limit_text
from .result import IKFailure, IKSolution
from .seeds import SeedLibrary
from .step import Newton

__all__ = ["IKSolver"]


class IKSolver:
    """Numerical inverse kinematics for a :class:`dexter_model.RobotModel` with an elbow.

    See :mod:`dexter_planner.ik` and :mod:`dexter_planner.ik.step` for the method and the reasons behind the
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
        Damped least squares near singularities (seed 000): when a step is
        larger than ``|r| / singular_epsilon`` (which proves that the smallest
        singular value of the task Jacobian is below ``singular_epsilon``),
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
        self.seed = seed
        self.newton = Newton(
            self.kernel, model.limits.lower, model.limits.upper,
            position_tolerance=self.position_tolerance, orientation_tolerance=self.orientation_tolerance,
            elbow_tolerance=self.elbow_tolerance, damping=damping, damping_gain=damping_gain,
            singular_epsilon=singular_epsilon, singular_damping=singular_damping, singular_step=singular_step,
            max_step=max_step, null_gain=null_gain, null_fade=null_fade, null_zone=null_zone,
            patience=patience, progress=progress)
        self.lower, self.upper = self.newton.lower, self.newton.upper
        self.home = [float(v) for v in model.home]
        self._all_joints = list(range(self.n))
        self._free_cache = {}
        self.reach = Reach(model)
        self.library_seeds = int(library_seeds)
        self.library = (SeedLibrary(self, size=int(library_size))
                        if library_size else None)

    # --- reach ------------------------------------------------------------

    @property
    def max_reach(self):
        """Largest distance from the shoulder centre to the wrist centre, m."""
        return self.reach.max_reach

    @property
    def tool_inv(self):
        """Inverse of the tool transform (4x4)."""
        return self.reach.tool_inv

    @property
    def wrist_in_last(self):
        """Wrist centre (origin of DH frame n-1) in the last DH frame, m."""
        return self.reach.wrist_in_last

    @property
    def wrist_in_goal(self):
        """Wrist centre in the end-effector frame, m."""
        return self.reach.wrist_in_goal

    def wrist_point(self, T_goal):
        """Wrist centre (origin of DH frame n-1) implied by an end-effector pose, same frame."""
        return self.reach.wrist_point(T_goal)

    def wrist_distance(self, T_goal):
        """Distance (m) from the shoulder centre to the wrist centre the goal implies."""
        return self.reach.wrist_distance(T_goal)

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
            reason = IKFailure.JOINT_LIMITS.reason("; ".join(self._limit_text(i, fixed[i]) for i in bad))
            return self._result(self._attempt_at(q, goal, has_elbow, elbow), IKFailure.JOINT_LIMITS, 0, 0, reason,
                                clamp=True)
        # Fast failure for goals beyond the reach (wrist centre W = p + R c).
        reason = self.reach.check(rows)
        if reason:
            return self._result(self._attempt_at(q, goal, has_elbow, elbow), IKFailure.UNREACHABLE, 0, 0, reason)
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
            attempt = self.newton.iterate(q, goal, free, has_elbow, elbow, 0)
            if attempt.converged:
                return self._result(attempt, None, 0, 0, "")
            reason = IKFailure.UNREACHABLE.reason(
                f"every joint is fixed and the goal is {attempt.position * 1000.0:.3f} mm / "
                f"{math.degrees(attempt.orientation):.3f} deg away")
            return self._result(attempt, IKFailure.UNREACHABLE, 0, 0, reason)
        if q0 is None and library is not None:
            q = self._library_starts(rows, has_elbow, elbow, fixed, 1)[0]
        attempt = self.newton.iterate(q, goal, free, has_elbow, elbow, iters)
        total = attempt.iterations
        if attempt.converged:
            return self._result(attempt, None, total, 0, "")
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
            attempt = self.newton.iterate(start, goal, free, has_elbow, elbow, iters)
            total += attempt.iterations
            if attempt.converged:
                return self._result(attempt, None, total, used, "")
            if attempt.merit < best.merit:
                best = attempt
        attempt, failure, reason = classify_failure(self.newton, best, goal, free, has_elbow, elbow, iters,
                                                    1 + used, self.model.joint_names)
        if failure is None:  # the run without the limits found a solution inside them
            return self._result(attempt, None, total + attempt.iterations, used, "")
        return self._result(attempt, failure, total, used, reason)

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
        return limit_text(self.model.joint_names[i], value, self.lower[i], self.upper[i])

    def _attempt_at(self, q, goal, has_elbow, elbow):
        """Residuals of ``q`` itself (for results of requests that were not iterated)."""
        attempt = self.newton.iterate(list(q), goal, self._all_joints, has_elbow, elbow, 0)
        attempt.merit = math.inf
        return attempt

    def _result(self, attempt, failure, iterations, restarts, reason, clamp=False):
        """The IKSolution of an attempt: a success when ``failure`` is None."""
        q = np.array(attempt.q, dtype=float)
        if clamp:
            q = np.clip(q, self.model.limits.lower, self.model.limits.upper)
        return IKSolution(
            q=q,
            success=failure is None,
            iterations=iterations,
            position_residual_mm=attempt.position * 1000.0,
            orientation_residual_deg=math.degrees(attempt.orientation),
            elbow_residual_deg=math.degrees(attempt.elbow),
            reason=reason,
            failure=failure,
            restarts=restarts,
            elbow_offset_mm=attempt.offset * 1000.0,
        )
