"""config/moveit_controllers.yaml names the driver's FollowJointTrajectory action and the arm's joints."""

from pathlib import Path

import yaml

from dexter_common import topics
from dexter_model import RobotModel

CONFIG = Path(__file__).resolve().parents[1] / "config" / "moveit_controllers.yaml"


def test_the_moveit_controller_is_the_drivers_action_with_every_joint():
    config = yaml.safe_load(CONFIG.read_text())
    assert config["moveit_controller_manager"] == "moveit_simple_controller_manager/MoveItSimpleControllerManager"
    manager = config["moveit_simple_controller_manager"]
    (name,) = manager["controller_names"]
    controller = manager[name]
    assert controller["type"] == "FollowJointTrajectory" and controller["default"] is True
    # MoveIt's action client: <controller name>/<action_ns>, in move_group's namespace (/dexter).
    assert f"{name}/{controller['action_ns']}" == topics.FOLLOW_JOINT_TRAJECTORY
    assert controller["joints"] == RobotModel.from_yaml("dexter").joint_names
