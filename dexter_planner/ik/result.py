"""Result of an inverse kinematics request and the reasons a request fails."""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

__all__ = [
    "REASON_UNREACHABLE",
    "REASON_JOINT_LIMITS",
    "REASON_SINGULAR",
    "REASON_ITERATION_LIMIT",
    "REASONS",
    "IKSolution",
]

REASON_UNREACHABLE = "unreachable"
REASON_JOINT_LIMITS = "joint limits"
REASON_SINGULAR = "singular"
REASON_ITERATION_LIMIT = "iteration limit"
REASONS = (REASON_UNREACHABLE, REASON_JOINT_LIMITS, REASON_SINGULAR, REASON_ITERATION_LIMIT)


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
