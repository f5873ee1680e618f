"""Why an inverse kinematics goal cannot be solved: the reach test and the classification of failures.

The kinds are the members of :class:`dexter_planner.ik.IKFailure`:

- before iterating, :class:`Reach` refuses goals beyond the arm's reach
  (``UNREACHABLE``), from the distance between the wrist centre the goal
  implies (origin of DH frame n-1, a point fixed in the end-effector frame)
  and the shoulder centre (on the J0 axis, where the J0 and J1 axes meet on
  Dexter), against the sum of the link lengths in between (1087.6 mm for
  Dexter; the bound is tight: the wrist centre reaches 1087.6 mm);
- after a failed solve, :func:`classify_failure` runs the best attempt once
  more without the joint limits: if that converges outside them, the goal
  needs a joint beyond its limits (``JOINT_LIMITS``, the message names the
  joint); otherwise the smallest singular value of the task Jacobian at the
  best configuration tells ``SINGULAR`` (below ``singular_epsilon``) from
  ``NOT_CONVERGED``.
"""

from __future__ import annotations

import math

import numpy as np

from .result import IKFailure

__all__ = ["Reach", "classify_failure", "limit_text", "sigma_min"]


class Reach:
    """Shoulder centre, wrist centre and maximum reach of a :class:`dexter_model.RobotModel`.

    Attributes
    ----------
    shoulder : numpy.ndarray
        Shoulder centre in the base frame, m: a fixed point on the J0 axis.
    wrist_in_last : numpy.ndarray
        Wrist centre (origin of DH frame n-1) in the last DH frame, m.
    wrist_in_goal : tuple of float
        The wrist centre in the end-effector frame (tool included), m.
    max_reach : float
        Largest shoulder-to-wrist distance, m (sum of the link lengths in between).
    wrist_fixed : bool
        Whether the wrist centre is fixed in the end-effector frame (last joint revolute).
    """

    def __init__(self, model):
        n = model.n
        base = np.asarray(model.base, dtype=float)
        # The shoulder centre: a fixed point on the J0 axis (d of a prismatic J0 varies: take 0).
        d0 = 0.0 if model.prismatic[0] else model.d[0]
        self.shoulder = base[:3, 3] + d0 * base[:3, 2]
        # Last DH row: o_n = o_{n-1} + d_n z_{n-1} + a_n x_n, z_{n-1} = R_n (0, sin a_n, cos a_n).
        self.wrist_in_last = np.array([-model.a[-1], -model.d[-1] * math.sin(model.alpha[-1]),
                                       -model.d[-1] * math.cos(model.alpha[-1])])
        self.tool_inv = np.linalg.inv(model.tool)
        self.wrist_fixed = not model.prismatic[-1]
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

    def check(self, rows):
        """Reason why the goal (4x4 nested lists, m) is beyond the reach, ``""`` if it is not.

        The reason starts with :attr:`IKFailure.UNREACHABLE`'s value.
        """
        (r00, r01, r02, px), (r10, r11, r12, py), (r20, r21, r22, pz) = rows[0], rows[1], rows[2]
        cx, cy, cz = self.wrist_in_goal
        sx, sy, sz = self.shoulder_xyz
        wx = px + r00 * cx + r01 * cy + r02 * cz - sx
        wy = py + r10 * cx + r11 * cy + r12 * cz - sy
        wz = pz + r20 * cx + r21 * cy + r22 * cz - sz
        distance = math.sqrt(wx * wx + wy * wy + wz * wz)
        if self.wrist_fixed and distance > self.max_reach * (1.0 + 1e-9):
            return IKFailure.UNREACHABLE.reason(
                f"the wrist centre would be {distance * 1000.0:.1f} mm from the shoulder, "
                f"beyond the maximum reach of {self.max_reach * 1000.0:.1f} mm")
        return ""


def limit_text(name, value, lower, upper):
    """``"J3 = 130.000 deg is outside its limits [-120.0, 120.0] deg"`` (values in rad)."""
    return (f"{name} = {math.degrees(value):.3f} deg is outside its limits "
            f"[{math.degrees(lower):.1f}, {math.degrees(upper):.1f}] deg")


def sigma_min(kernel, q, free, has_elbow):
    """Smallest singular value of the (weighted) task Jacobian at ``q`` (rad, list)."""
    O, Z, _, p = kernel.frames(q)
    cols = kernel.jacobian_columns(O, Z, p, free)
    if has_elbow:
        _, offset, gS, gE, gW = kernel.elbow_terms(O)
        grad = kernel.elbow_gradient(O, Z, gS, gE, gW)
        for c, j in zip(cols, free):
            c.append(offset * grad[j])
    return float(np.linalg.svd(np.array(cols), compute_uv=False)[-1])


def classify_failure(newton, best, goal, free, has_elbow, elbow, max_iterations, attempts, joint_names):
    """Why the best attempt of a failed solve did not reach the goal.

    Parameters
    ----------
    newton : dexter_planner.ik.step.Newton
        The iteration that failed.
    best : dexter_planner.ik.step.Attempt
        The attempt with the smallest error.
    goal, free, has_elbow, elbow, max_iterations
        As for :meth:`Newton.iterate`.
    attempts : int
        Attempts made (for the message).
    joint_names : sequence of str
        Names of the joints (for the message).

    Returns
    -------
    tuple
        ``(attempt, failure, reason)``: with ``failure`` None the attempt is a
        solution found after all (by the run without limits, which came out
        inside them); otherwise ``attempt`` is ``best``, ``failure`` an
        :class:`IKFailure` and ``reason`` the message.
    """
    lower, upper = newton.lower, newton.upper
    # Would the goal be reached without the joint limits?
    loose = newton.iterate(list(best.q), goal, free, has_elbow, elbow, max_iterations, clamp=False)
    if loose.converged:
        outside = [i for i in range(newton.n) if not lower[i] <= loose.q[i] <= upper[i]]
        if not outside:
            return loose, None, ""
        details = "; ".join(limit_text(joint_names[i], loose.q[i], lower[i], upper[i]) for i in outside)
        return best, IKFailure.JOINT_LIMITS, IKFailure.JOINT_LIMITS.reason(f"the solution found needs {details}")
    distance = f"{best.position * 1000.0:.3f} mm / {math.degrees(best.orientation):.3f} deg from the goal"
    sigma = sigma_min(newton.kernel, best.q, free, has_elbow)
    if sigma < newton.singular_epsilon:
        failure = IKFailure.SINGULAR
        details = f"stopped at a singular configuration (smallest singular value {sigma:.2g}) {distance}"
    else:
        failure = IKFailure.NOT_CONVERGED
        details = f"no convergence in {attempts} attempts; best {distance}"
    return best, failure, failure.reason(details)
