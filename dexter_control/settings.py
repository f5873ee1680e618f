"""Every setting of the controller, declared once (defaults from the robot configuration, ROS parameters by name)."""

from dataclasses import dataclass

from dexter_model.settings import SettingsBase, setting

from .laws import MODES


@dataclass(frozen=True)
class ControllerSettings(SettingsBase):
    """Trajectory tracking; each field is a ``dexter_controller`` parameter of the same name."""

    mode: str = setting("feed-forward: pd_gravity, computed_torque or pid_only", config_key="controller.mode",
                        choices=MODES)
    rate_hz: float = setting("command rate, Hz: one command per joint_states sample at most",
                             config_key="controller.rate_hz", low=1.0, high=1000.0)
    horizon_samples: int = setting("reference samples per joint_command", config_key="controller.horizon_samples",
                                   low=1, high=100)
    cartesian_gain: float = setting("operational-space correction of Cartesian moves: velocity gain K, 1/s",
                                    config_key="controller.cartesian_gain_1_s", low=0.0, high=100.0)
    cartesian_position_gain: float = setting(
        "operational-space correction: position gain k_p, dimensionless (both 0 = off)",
        config_key="controller.cartesian_position_gain", low=0.0, high=5.0)
    payload: bool = setting("the controller's dynamics model includes the configured payload", default=False)
    elasticity_compensation: bool = setting(
        "static compensation of the elastic transmissions (driver transmission:=cable): track the links estimated "
        "from the encoders and the stiffness model under gravity (and the payload when known), and pre-deflect "
        "the encoder references so that the true links, not only the encoders, reach the goal; off: the encoders "
        "reach it, as the Dexter's own controller does", default=False)
    status_period: float = setting("spacing of EXECUTING reports of the Dexter moves, s of sim time",
                                   config_key="controller.status_period_s", low=0.001, high=10.0)
    feedback_period: float = setting(
        "spacing of EXECUTING reports of followed trajectories (FollowJointTrajectory feedback), s of sim time",
        config_key="controller.feedback_period_s", low=0.001, high=1.0)

    @property
    def period(self):
        """Controller period, s (spacing of the horizon samples)."""
        return 1.0 / self.rate_hz
