"""IK along a sampled path with bisection refinement (pure numpy, no ROS).

A Cartesian line is sampled at path parameters ``s`` (those of the planner's
sample times under the nominal time law) and solved sample to sample, each
solve warm-started from the previous solution. Where two consecutive
solutions differ by more than the largest joint step (or the solve fails),
the interval is halved: the midpoint is solved from the earlier sample and
both halves are checked again, down to ``1 / 2**max_bisections`` of the
original interval.

- A fast passage (near a singularity the joints turn quickly for a small
  motion of the hand, but continuously) ends up as a run of closer samples,
  each step within the limit: a bounded joint rate along ``s``
  (``max_step`` per finest spacing at most). The inserted samples go into the
  path (non-uniform ``s``) and the time law slows the motion there.
- A jump that is still there at the finest spacing is a discontinuity of the
  solution branch; a solve that still fails there is a real IK failure. Both
  refuse the path with a named cause (:class:`PathFault`) and the ``s`` where
  it happens.

Redundancy (``move_arm_c``: 8 joints for pose + elbow angle, one degree of
freedom left, the arm's self-motion): the warm-started solves keep the
redundant joints wherever the previous sample left them, which is one choice
among many. Where that choice runs into a joint limit or a singular crossing
that another choice would pass, the line is not refused at once:
:func:`follow_line` follows it again twice, sweeping the self-motion at a
steady rate (:class:`SelfMotion`, once in each direction) while the hand
follows the line, and keeps the first sweep that reaches the end. A line
refused after both sweeps names the fault of the first pass.
"""

from __future__ import annotations

import enum
import math
from dataclasses import dataclass, field

import numpy as np

from .ik import IKFailure
from .ik.failure import sigma_min

__all__ = ["PathFault", "PathSamples", "SelfMotion", "follow_line", "follow_path"]


class PathFault(enum.Enum):
    """Why a path has no continuous IK solution; the value opens the refusal's reason."""

    JOINT_LIMIT = "joint limit reached"
    SINGULAR = "singular crossing"
    WORKSPACE = "workspace exit"
    NOT_CONVERGED = "IK lost the path"


#: The kind of path fault an IK failure at the finest spacing stands for.
_FAULT_OF_IK = {
    IKFailure.UNREACHABLE: PathFault.WORKSPACE,
    IKFailure.JOINT_LIMITS: PathFault.JOINT_LIMIT,
    IKFailure.SINGULAR: PathFault.SINGULAR,
    IKFailure.NOT_CONVERGED: PathFault.NOT_CONVERGED,
}

# Rows of the task along a Cartesian path: pose (6) and elbow angle.
_TASK_ROWS = 7

# A joint this close to a limit (rad) is at it: the IK clamps its iterates into the limits.
_AT_LIMIT_RAD = 1e-6


@dataclass
class PathSamples:
    """Joint solutions along a path, or the fault that stops it.

    Attributes
    ----------
    success : bool
        Every sample solved, every step within the limit.
    s : numpy.ndarray
        Path parameters of the samples, shape (m,), increasing, in [0, 1]
        (the requested ones plus those the refinement inserted).
    positions : numpy.ndarray
        Joint solutions, rad, shape (m, n); up to the fault on failure.
    inserted : int
        Samples inserted by the refinement.
    reason : str
        Why the path is refused, ``""`` on success; opens with the fault's value and ``at s = ...``.
    fault : PathFault or None
        The cause; None on success.
    fault_s : float
        Path parameter of the fault (the last sample solved before it); NaN on success.
    ik_failure : IKFailure or None
        The IK failure kind when the path ends in a failed solve.
    self_motion : int
        Direction of the self-motion sweep the path was found with (+1 or -1), 0 for none.
    """

    success: bool
    s: np.ndarray
    positions: np.ndarray
    inserted: int = 0
    reason: str = ""
    fault: PathFault | None = None
    fault_s: float = math.nan
    ik_failure: IKFailure | None = field(default=None)
    self_motion: int = 0


def _at_limits(model, q):
    """Names and limits (deg) of the joints of ``q`` that sit at a limit."""
    lower, upper = model.limits.lower, model.limits.upper
    out = []
    for j, v in enumerate(q):
        for bound in (lower[j], upper[j]):
            if abs(v - bound) <= _AT_LIMIT_RAD:
                out.append(f"{model.joint_names[j]} at its limit {math.degrees(bound):.1f} deg")
    return out


def _singularity_figures(model, kernel, q, free):
    """Where ``q`` is singular: the task Jacobian's smallest singular value, the elbow offset, the S-W line's tilt.

    The elbow angle is undefined where the elbow is on the shoulder-wrist line (offset 0) and where that
    line is vertical (its reference, the base z axis less its component along the line, vanishes).
    """
    sigma = sigma_min(kernel, [float(v) for v in q], free, True)
    frames = model.frames(q)
    s, _, w = model.elbow_frames
    u = frames[w, :3, 3] - frames[s, :3, 3]
    tilt = math.degrees(math.atan2(math.hypot(u[0], u[1]), abs(u[2])))
    offset = model.elbow(q, frames)[2]
    return (f"smallest singular value of the pose + elbow Jacobian {sigma:.3g}, "
            f"elbow {1000.0 * offset:.1f} mm off the shoulder-wrist line, that line {tilt:.4f} deg from vertical")


def _fault(model, ik, free, s_a, q_a, s_b, solution, max_step, describe):
    """Classify what stops the path between ``s_a`` (solved, ``q_a``) and ``s_b`` at the finest spacing."""
    kernel = ik.kernel
    where = describe(s_a)
    if not solution.success:
        fault = _FAULT_OF_IK[solution.failure]
        limits = _at_limits(model, q_a)
        if fault is PathFault.NOT_CONVERGED and limits:
            fault = PathFault.JOINT_LIMIT
        elif (fault is PathFault.NOT_CONVERGED
              and sigma_min(kernel, [float(v) for v in q_a], free, True) < ik.newton.singular_epsilon):
            fault = PathFault.SINGULAR
        extra = "; ".join(limits) if fault is PathFault.JOINT_LIMIT and limits else ""
        if fault is PathFault.SINGULAR:
            extra = _singularity_figures(model, kernel, q_a, free)
        detail = f"{solution.reason}" + (f" ({extra})" if extra else "")
        return fault, f"{fault.value} at s = {s_a:.4f}{where}: IK fails: {detail}"
    delta = np.abs(solution.q - q_a)
    j = int(np.argmax(delta))
    jump = (f"the IK solution jumps {math.degrees(delta[j]):.2f} deg on {model.joint_names[j]} within "
            f"ds = {s_b - s_a:.2g} (limit {math.degrees(max_step):.1f} deg)")
    limits = _at_limits(model, q_a) + [f"beyond it {t}" for t in _at_limits(model, solution.q)]
    if limits:
        return (PathFault.JOINT_LIMIT,
                f"{PathFault.JOINT_LIMIT.value} at s = {s_a:.4f}{where}: {'; '.join(limits)}; {jump}")
    figures = _singularity_figures(model, kernel, q_a, free)
    return PathFault.SINGULAR, f"{PathFault.SINGULAR.value} at s = {s_a:.4f}{where}: {jump}; {figures}"


def follow_path(model, ik, solve, s_grid, q_start, max_step, max_bisections, free, describe=lambda s: "",
                drift=None):
    """Solve the IK at every ``s`` of ``s_grid``, bisecting where the solution jumps or the solve fails.

    Parameters
    ----------
    model : dexter_model.RobotModel
        Robot (joint names and limits, for the messages).
    ik : dexter_planner.ik.IKSolver
        The solver behind ``solve`` (its kernel and singular threshold, for the messages).
    solve : callable
        ``solve(s, q_warm) -> IKSolution``: the IK of the path's pose at ``s``, warm-started from ``q_warm``.
    s_grid : array_like
        Increasing path parameters, the first one that of ``q_start``.
    q_start : array_like
        Joint solution at ``s_grid[0]``, rad.
    max_step : float
        Largest change of any joint between consecutive samples, rad.
    max_bisections : int
        Halvings of an interval of ``s_grid`` before a jump or a failed solve counts as real.
    free : list of int
        Joints the IK solves for (for the singular-value figure).
    describe : callable, optional
        ``describe(s) -> str`` appended after ``at s = ...`` in a reason (e.g. the distance along the line).
    drift : callable, optional
        ``drift(q, ds) -> dq`` (rad): added to the warm start of each solve from ``q`` over ``ds`` of the
        path (a :class:`SelfMotion`); None: each solve starts from the sample before it.

    Returns
    -------
    PathSamples
    """
    # Without a redundant joint the solution near the last sample is locally unique: a warm start predicted
    # along the path converges to it. With one, the prediction's self-motion part is replaced by the one a
    # Newton step from the last sample would make (Newton.predicted_motion): a self-motion of its own would
    # carry on from sample to sample (the redundant joints would drift, not stay where the last sample
    # left them).
    unique, newton = len(free) <= _TASK_ROWS, ik.newton
    s_grid = np.asarray(s_grid, dtype=float)
    s_out = [float(s_grid[0])]
    q_out = [np.asarray(q_start, dtype=float)]
    for k in range(1, s_grid.size):
        target_end = float(s_grid[k])
        finest = (target_end - s_out[-1]) / (2 ** max_bisections)
        targets = [target_end]
        while targets:
            target = targets[-1]
            s_a, q_a = s_out[-1], q_out[-1]
            if drift is not None:
                warm = q_a + drift(q_a, target - s_a)
            elif len(s_out) > 1:
                # The joints change smoothly along s: the line through the last two samples predicts the
                # next solution far closer than the last sample does (no Newton step or one instead of two).
                ahead = (q_a - q_out[-2]) * ((target - s_a) / (s_a - s_out[-2]))
                warm = q_a + (ahead if unique else newton.predicted_motion(q_a.tolist(), ahead, free))
            else:
                warm = q_a
            solution = solve(target, warm)
            if solution.success and np.abs(solution.q - q_a).max() <= max_step:
                s_out.append(target)
                q_out.append(solution.q)
                targets.pop()
                continue
            if target - s_a <= finest * (1.0 + 1e-9):
                fault, reason = _fault(model, ik, free, s_a, q_a, target, solution, max_step, describe)
                return PathSamples(False, np.array(s_out), np.array(q_out), len(s_out) - k, reason, fault, s_a,
                                   solution.failure)
            targets.append(0.5 * (s_a + target))
    return PathSamples(True, np.array(s_out), np.array(q_out), len(s_out) - s_grid.size)


class SelfMotion:
    """A steady motion along the self-motion of a task with one redundant joint.

    The self-motion direction at ``q`` is the unit null vector of the pose + elbow Jacobian of the free
    joints, its sign kept from one call to the next (the sweep does not turn back).

    Parameters
    ----------
    kernel : dexter_model.kernel.FusedKernel
        Forward kinematics, Jacobian and elbow terms.
    free : list of int
        Joints the IK solves for: one more than the 7 task rows.
    rate : float
        Joint motion along the unit null vector per unit of path parameter, rad; its sign is the direction.
    cap : float
        Largest change of any joint per call, rad (keeps the sweep well inside the step check).
    """

    def __init__(self, kernel, free, rate, cap):
        if len(free) != _TASK_ROWS + 1:
            raise ValueError(f"a self-motion needs one redundant joint: {len(free)} free joints for 7 task rows")
        self.kernel, self.free, self.rate, self.cap = kernel, list(free), float(rate), float(cap)
        self._last = None

    def direction(self, q):
        """Unit null vector (n,) of the pose + elbow Jacobian at ``q`` (rad), oriented like the last one."""
        kernel = self.kernel
        O, Z, _, p = kernel.frames([float(v) for v in q])
        _, offset, gS, gE, gW = kernel.elbow_terms(O)
        grad = kernel.elbow_gradient(O, Z, gS, gE, gW)
        cols = kernel.jacobian_columns(O, Z, p, self.free)
        J = np.array([c + [offset * grad[j]] for c, j in zip(cols, self.free)]).T
        v = np.linalg.svd(J)[2][-1]
        if self._last is not None and float(v @ self._last) < 0.0:
            v = -v
        self._last = v
        out = np.zeros(kernel.n)
        out[self.free] = v
        return out

    def __call__(self, q, ds):
        """Joint motion (n,) rad along the self-motion at ``q`` over ``ds`` of the path."""
        step = self.direction(q) * (self.rate * ds)
        peak = float(np.abs(step).max())
        return step * (self.cap / peak) if peak > self.cap else step


def follow_line(model, ik, solve, s_grid, q_start, max_step, max_bisections, free, describe=lambda s: "",
                sweep_rate=0.0):
    """:func:`follow_path`, then, if it fails on a redundant task, the same path with self-motion sweeps.

    Parameters
    ----------
    model, ik, solve, s_grid, q_start, max_step, max_bisections, free, describe
        As for :func:`follow_path`.
    sweep_rate : float
        Rate of the sweeps, rad of self-motion per unit of path parameter (0: no sweep); each call moves
        the joints by at most a third of ``max_step``. Only for one redundant joint (8 free joints for
        the 7 rows of pose + elbow angle, ``move_arm_c``).

    Returns
    -------
    PathSamples
        The first path that succeeds (``self_motion`` says with which sweep); else the first pass's
        fault, its reason followed by where the sweeps stopped.
    """
    path = follow_path(model, ik, solve, s_grid, q_start, max_step, max_bisections, free, describe)
    if path.success or sweep_rate <= 0.0 or len(free) != _TASK_ROWS + 1:
        return path
    stops = []
    for sign in (1, -1):
        sweep = SelfMotion(ik.kernel, free, sign * sweep_rate, max_step / 3.0)
        retry = follow_path(model, ik, solve, s_grid, q_start, max_step, max_bisections, free, describe, sweep)
        if retry.success:
            retry.self_motion = sign
            return retry
        stops.append(f"{retry.fault.value} at s = {retry.fault_s:.4f}")
    path.reason += f" (sweeping the self-motion either way instead: {', '.join(stops)})"
    return path
