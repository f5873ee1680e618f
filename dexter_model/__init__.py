"""What every Dexter package shares that needs no ROS (numpy and the standard library, never rclpy).

- The robot model: DH kinematics, Jacobian, elbow angle (:mod:`~dexter_model.robot`,
  :mod:`~dexter_model.kernel`, :mod:`~dexter_model.elbow`, :mod:`~dexter_model.pose`), the URDF and
  its link frames, the cable coupling and transmission data and their statics.
- Sampled trajectories and their evaluation (:mod:`~dexter_model.trajectory`).
- The contracts between the nodes: the motion states and error codes of ``motion_status``
  (:mod:`~dexter_model.motion_state`), the FollowJointTrajectory goal and tolerance rules
  (:mod:`~dexter_model.trajectory_goal`), and the settings framework every node declares its
  parameters with (:mod:`~dexter_model.settings`).
- Locating and loading the robot configuration (:mod:`~dexter_model.config`).

The node packages import this one and ``dexter_common`` (the ROS helpers), never each other: what
two nodes share without ROS comes here.
"""

from .config import config_dir, config_path, load_config
from .robot import RobotModel

__all__ = ["RobotModel", "config_dir", "config_path", "load_config"]
