"""Checks of the Dexter move requests, in Dexter units, before anything moves.

Each function returns a reason string ("" when the request is acceptable), so
that the service can answer ``success: false`` with a message naming what was
wrong and what the limit is.
"""

import math

import numpy as np


def _non_finite(name, values):
    for i, v in enumerate(values):
        if not math.isfinite(v):
            return f"{name}[{i}] is not a finite number ({v})"
    return ""


def check_velocity(velocity):
    """The velocity ratio must lie in (0, 1]."""
    if not math.isfinite(velocity):
        return f"velocity is not a finite number ({velocity})"
    if not 0.0 < velocity <= 1.0:
        return f"velocity {velocity} outside (0, 1]: it is a ratio of the maximum velocity"
    return ""


def check_joint_goal(model, q_deg, velocity):
    """Reason to refuse a ``move_arm_q`` goal (degrees), or ""."""
    q_deg = [float(v) for v in q_deg]
    if len(q_deg) != model.n:
        return f"q needs {model.n} joint angles, got {len(q_deg)}"
    reason = _non_finite("q", q_deg) or check_velocity(velocity)
    if reason:
        return reason
    violations = model.limit_violations(model.from_user(q_deg))
    if violations:
        return "target outside joint limits: " + "; ".join(violations)
    return ""


def check_cartesian_goal(model, p, elbow, velocity, j0=None):
    """Reason to refuse a ``move_arm_c`` / ``move_arm_c7`` goal (mm, degrees), or ""."""
    p = [float(v) for v in p]
    if len(p) != 6:
        return f"p needs 6 values [x y z phi theta psi], got {len(p)}"
    reason = _non_finite("p", p)
    if not reason and not math.isfinite(elbow):
        reason = f"elbow is not a finite number ({elbow})"
    if not reason and j0 is not None and not math.isfinite(j0):
        reason = f"j0 is not a finite number ({j0})"
    reason = reason or check_velocity(velocity)
    if reason:
        return reason
    if j0 is not None:
        lo, hi = np.degrees(model.limits.lower[0]), np.degrees(model.limits.upper[0])
        if not lo <= j0 <= hi:
            return f"j0 = {j0:.3f} deg outside the J0 limits [{lo:.1f}, {hi:.1f}] deg"
    return ""
