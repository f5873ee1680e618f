"""The tf2_msgs and control_msgs types match a real ROS 2 Jazzy peer's (RIHS01 type hashes).

The hash (REP 2011) covers the type name and every field's name and type, recursively; it leaves
out comments, constants and default values. Equal hashes mean that a real Jazzy peer sees the
same type, whether the package came from interfaces/ (built by `make setup`) or from a ROS
install.

The expected values, and where they come from, are in jazzy_type_hashes.py.
"""

import json
import importlib
from pathlib import Path

import pytest

from jazzy_type_hashes import EXPECTED

# The interface files whose type description lists the types above.
SOURCES = ["tf2_msgs/msg/TFMessage", "control_msgs/msg/JointTolerance",
           "control_msgs/msg/JointComponentTolerance", "control_msgs/action/FollowJointTrajectory"]


def share_dir(package):
    """share/<package> of the prefix the imported Python package belongs to.

    Walks up from the module (``<prefix>/lib/pythonX.Y/site-packages/<package>``) so that the
    type description read is the one installed with the code in use, in a venv or a colcon
    install alike.
    """
    module = importlib.import_module(package)
    for parent in Path(module.__file__).resolve().parents:
        candidate = parent / "share" / package
        if (candidate / "package.xml").is_file():
            return candidate
    raise FileNotFoundError(f"no share/{package}/package.xml above {module.__file__}")


def installed_hashes():
    """{type name: hash string} from the installed type descriptions (<Type>.json)."""
    hashes = {}
    for source in SOURCES:
        package, kind, name = source.split("/")
        description = json.loads((share_dir(package) / kind / f"{name}.json").read_text())
        for entry in description["type_hashes"]:
            hashes[entry["type_name"]] = entry["hash_string"]
    return hashes


@pytest.mark.parametrize("type_name", sorted(EXPECTED))
def test_type_hash_equals_jazzy(type_name):
    found = installed_hashes().get(type_name)
    assert found == "RIHS01_" + EXPECTED[type_name], (
        f"{type_name}: installed type description says {found}; a Jazzy peer has "
        f"RIHS01_{EXPECTED[type_name]}")


def test_python_types_have_the_upstream_fields_and_constants():
    from control_msgs.action import FollowJointTrajectory
    from control_msgs.msg import JointComponentTolerance, JointTolerance
    from tf2_msgs.msg import TFMessage

    assert list(TFMessage.get_fields_and_field_types()) == ["transforms"]
    assert list(JointTolerance.get_fields_and_field_types()) == [
        "name", "position", "velocity", "acceleration"]
    assert list(JointComponentTolerance.get_fields_and_field_types()) == [
        "joint_name", "component", "position", "velocity", "acceleration"]
    assert [JointComponentTolerance.X_AXIS, JointComponentTolerance.Y_AXIS,
            JointComponentTolerance.Z_AXIS, JointComponentTolerance.TRANSLATION,
            JointComponentTolerance.ROTATION] == [1, 2, 3, 4, 5]
    result = FollowJointTrajectory.Result
    assert [result.SUCCESSFUL, result.INVALID_GOAL, result.INVALID_JOINTS,
            result.OLD_HEADER_TIMESTAMP, result.PATH_TOLERANCE_VIOLATED,
            result.GOAL_TOLERANCE_VIOLATED] == [0, -1, -2, -3, -4, -5]
    assert list(FollowJointTrajectory.Feedback.get_fields_and_field_types()) == [
        "header", "joint_names", "desired", "actual", "error",
        "multi_dof_joint_names", "multi_dof_desired", "multi_dof_actual", "multi_dof_error"]
