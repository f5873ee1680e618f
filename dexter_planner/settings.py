"""Every setting of the planner, declared once (defaults from the robot configuration, ROS parameters by name)."""

import math
from dataclasses import dataclass

from dexter_model.settings import SettingsBase, setting

#: Joint time laws of joint moves.
PROFILES = ("trapezoidal", "quintic")


@dataclass(frozen=True)
class PlannerSettings(SettingsBase):
    """Planner limits and checks; each field is a ``dexter_planner`` parameter of the same name."""

    sample_rate_hz: float = setting(
        "rate of the trajectory samples and of the IK along Cartesian paths, Hz (then interpolated by the "
        "controller)", config_key="planner.sample_rate_hz", low=10.0, high=1000.0)
    default_profile: str = setting("joint time law when a request names none",
                                   config_key="planner.default_profile", choices=PROFILES)
    max_cartesian_speed_m_s: float = setting("end-effector speed at velocity ratio 1, m/s",
                                             config_key="limits.max_cartesian_speed_m_s", low=0.001, high=2.0)
    max_angular_speed_deg_s: float = setting("end-effector (and elbow) angular speed at velocity ratio 1, deg/s",
                                             config_key="limits.max_angular_speed_deg_s", low=0.1, high=360.0)
    max_joint_step_deg: float = setting(
        "largest joint change between two IK samples of a Cartesian path; where it is exceeded the interval is "
        "bisected, deg", config_key="planner.max_joint_step_deg", low=0.01, high=90.0)
    max_bisections: int = setting(
        "halvings of a sample interval of a Cartesian path where the IK jumps or fails: a jump (or failure) "
        "still there at 1/2^n of the interval refuses the plan, a continuous solution is kept with the samples "
        "inserted (and the motion slowed there)", config_key="planner.max_bisections", low=0, high=30)
    self_motion_sweep_deg: float = setting(
        "where a Cartesian line of a task with one redundant joint (move_arm_c) is refused, it is followed "
        "again sweeping the arm's self-motion at this rate, once each way: joint motion along the unit "
        "self-motion direction per whole line (at most a third of max_joint_step_deg per sample), deg; "
        "0: no sweep", config_key="planner.self_motion_sweep_deg", low=0.0, high=3600.0)
    goal_restarts: int = setting(
        "random restarts of the goal's IK before a Cartesian line is planned, after the warm start from the "
        "measured joints and the seed library's nearest entries (the IK solver's own default, 100, is for cold "
        "solves; a goal that none of these starts reaches is refused without the rest)",
        config_key="planner.goal_restarts", low=0, high=1000)
    final_position_tolerance_mm: float = setting(
        "largest position error of the planned final configuration of a Cartesian move, mm",
        config_key="planner.final_position_tolerance_mm", low=1e-6, high=10.0)
    final_orientation_tolerance_deg: float = setting(
        "largest orientation error of the planned final configuration, deg",
        config_key="planner.final_orientation_tolerance_deg", low=1e-7, high=10.0)
    final_elbow_tolerance_deg: float = setting(
        "largest elbow-angle error of the planned final configuration, deg",
        config_key="planner.final_elbow_tolerance_deg", low=1e-6, high=10.0)

    @property
    def sample_period_s(self):
        """Spacing of the samples, s."""
        return 1.0 / self.sample_rate_hz

    @property
    def max_angular_speed_rad_s(self):
        """End-effector angular speed at velocity ratio 1, rad/s."""
        return math.radians(self.max_angular_speed_deg_s)

    @property
    def max_joint_step_rad(self):
        """Largest joint change between two IK samples, rad."""
        return math.radians(self.max_joint_step_deg)
