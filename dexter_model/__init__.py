"""Pure-numpy robot model shared by every Dexter node: DH kinematics, Jacobian, elbow angle."""

from .config import config_dir, config_path, load_config
from .robot import RobotModel

__all__ = ["RobotModel", "config_dir", "config_path", "load_config"]
