"""Result of an inverse kinematics request and the kinds of failure."""

from __future__ import annotations

import enum
import math
from dataclasses import dataclass, field

import numpy as np

__all__ = ["IKFailure", "IKSolution"]


class IKFailure(enum.Enum):
    """Why an inverse kinematics request has no solution.

    The value is the word the human-readable ``IKSolution.reason`` starts with
    (``"<value>: <details>"``).

    Attributes
    ----------
    UNREACHABLE
        The goal is beyond the arm's reach: the wrist centre it implies is
        farther from the shoulder centre than the links between them reach
        (checked before iterating), or every joint is fixed and the goal is
        missed.
    JOINT_LIMITS
        A fixed joint value is outside its limits, or the only solution found
        needs a joint outside its limits (the message names the joint).
    SINGULAR
        The iteration ended at a singular configuration without reaching the
        goal (typically a goal at the boundary of the workspace).
    NOT_CONVERGED
        No attempt converged, away from any singularity (the attempts ran
        out of iterations or stopped making progress).
    """

    UNREACHABLE = "unreachable"
    JOINT_LIMITS = "joint limits"
    SINGULAR = "singular"
    NOT_CONVERGED = "iteration limit"

    def reason(self, details):
        """The human-readable reason ``"<value>: <details>"``."""
        return f"{self.value}: {details}"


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
        ``""`` on success, otherwise the value of :attr:`failure` followed by
        ``": "`` and a human-readable explanation.
    failure : IKFailure or None
        The kind of failure; ``None`` exactly when ``success``.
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
    failure: IKFailure | None = None
    restarts: int = 0
    elbow_offset_mm: float = field(default=math.nan, repr=False)

    def __post_init__(self):
        if self.success != (self.failure is None):
            raise ValueError(f"an IK solution with success={self.success} cannot have failure={self.failure}")

    @property
    def q_deg(self):
        """Joint vector in degrees (revolute joints)."""
        return np.degrees(self.q)
