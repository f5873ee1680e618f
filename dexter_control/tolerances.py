"""The Dexter moves' completion and abort criteria, from the configuration (no ROS).

A followed trajectory brings its own tolerances (:class:`~dexter_model.trajectory_goal.ResolvedTolerances`);
these are the defaults the controller's section of the configuration gives every Dexter move.
"""

import math
from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class Tolerances:
    """Completion and abort criteria (SI units).

    Attributes
    ----------
    goal : numpy.ndarray
        Per-joint goal tolerance of joint moves, rad.
    path : numpy.ndarray
        Per-joint largest tracking error during the motion, rad; more aborts.
    stopped_velocity : numpy.ndarray
        Per-joint velocity below which the arm counts as settled, rad/s.
    goal_time : float
        Time allowed after the planned end to meet the goal tolerance, s.
    settle_time : float
        Time the goal tolerance must hold without a break before success, s
        (an arm passing through the goal at the planned end has not arrived).
    position, orientation, elbow : float
        Cartesian moves: goal tolerances of the measured pose (m, rad) and elbow angle (rad).
    """

    goal: np.ndarray
    path: np.ndarray
    stopped_velocity: np.ndarray
    goal_time: float
    settle_time: float
    position: float
    orientation: float
    elbow: float

    @classmethod
    def from_config(cls, controller, joint_names):
        """Tolerances from the ``controller`` section of the configuration."""
        constraints = controller["constraints"]

        def column(key):
            return np.radians([float(constraints[name][key]) for name in joint_names])

        return cls(goal=column("goal_deg"), path=column("trajectory_deg"),
                   stopped_velocity=column("stopped_velocity_deg_s"),
                   goal_time=float(controller["goal_time_tolerance_s"]),
                   settle_time=float(controller["settle_time_s"]),
                   position=float(controller["cartesian_goal_mm"]) / 1000.0,
                   orientation=math.radians(float(controller["cartesian_goal_deg"])),
                   elbow=math.radians(float(controller["elbow_goal_deg"])))
