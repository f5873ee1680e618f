"""The tf2_msgs, control_msgs and simulation_interfaces types match a real ROS 2 Jazzy peer's
(RIHS01 type hashes).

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
           "control_msgs/msg/JointComponentTolerance", "control_msgs/action/FollowJointTrajectory",
           "simulation_interfaces/msg/Result", "simulation_interfaces/msg/SimulationState",
           "simulation_interfaces/msg/SimulatorFeatures", "simulation_interfaces/srv/ResetSimulation",
           "simulation_interfaces/srv/GetSimulationState", "simulation_interfaces/srv/StepSimulation"]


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


def test_simulation_interfaces_python_types_have_the_upstream_fields_and_constants():
    from simulation_interfaces.action import SimulateSteps
    from simulation_interfaces.msg import Result, SimulationState, SimulatorFeatures
    from simulation_interfaces.srv import (GetSimulationState, GetSimulatorFeatures,
                                           ResetSimulation, SetSimulationState, StepSimulation)

    assert list(Result.get_fields_and_field_types()) == ["result", "error_message"]
    assert [Result.RESULT_FEATURE_UNSUPPORTED, Result.RESULT_OK, Result.RESULT_NOT_FOUND,
            Result.RESULT_INCORRECT_STATE, Result.RESULT_OPERATION_FAILED] == [0, 1, 2, 3, 4]
    assert list(SimulationState.get_fields_and_field_types()) == ["state"]
    assert [SimulationState.STATE_STOPPED, SimulationState.STATE_PLAYING,
            SimulationState.STATE_PAUSED, SimulationState.STATE_QUITTING,
            SimulationState.STATE_NO_WORLD, SimulationState.STATE_LOADING_WORLD] == [0, 1, 2, 3, 4, 5]
    assert SimulatorFeatures.get_fields_and_field_types() == {
        "features": "sequence<uint16>", "spawn_formats": "sequence<string>",
        "custom_info": "string"}
    assert [SimulatorFeatures.SIMULATION_RESET, SimulatorFeatures.SIMULATION_RESET_TIME,
            SimulatorFeatures.SIMULATION_RESET_STATE, SimulatorFeatures.SIMULATION_RESET_SPAWNED,
            SimulatorFeatures.SIMULATION_STATE_GETTING, SimulatorFeatures.SIMULATION_STATE_SETTING,
            SimulatorFeatures.SIMULATION_STATE_PAUSE] == [20, 21, 22, 23, 24, 25, 26]
    assert [SimulatorFeatures.STEP_SIMULATION_SINGLE, SimulatorFeatures.STEP_SIMULATION_MULTIPLE,
            SimulatorFeatures.STEP_SIMULATION_ACTION] == [31, 32, 33]
    assert list(GetSimulatorFeatures.Request.get_fields_and_field_types()) == []
    assert list(GetSimulatorFeatures.Response.get_fields_and_field_types()) == ["features"]
    assert list(ResetSimulation.Request.get_fields_and_field_types()) == ["scope"]
    assert [ResetSimulation.Request.SCOPE_DEFAULT, ResetSimulation.Request.SCOPE_TIME,
            ResetSimulation.Request.SCOPE_STATE, ResetSimulation.Request.SCOPE_SPAWNED,
            ResetSimulation.Request.SCOPE_ALL] == [0, 1, 2, 4, 255]
    assert list(ResetSimulation.Response.get_fields_and_field_types()) == ["result"]
    assert list(GetSimulationState.Response.get_fields_and_field_types()) == ["state", "result"]
    assert list(SetSimulationState.Request.get_fields_and_field_types()) == ["state"]
    response = SetSimulationState.Response
    assert [response.ALREADY_IN_TARGET_STATE, response.STATE_TRANSITION_ERROR,
            response.INCORRECT_TRANSITION] == [101, 102, 103]
    assert StepSimulation.Request.get_fields_and_field_types() == {"steps": "uint64"}
    assert StepSimulation.Request().steps == 1
    assert list(StepSimulation.Response.get_fields_and_field_types()) == ["result"]
    assert SimulateSteps.Goal.get_fields_and_field_types() == {"steps": "uint64"}
    assert list(SimulateSteps.Result.get_fields_and_field_types()) == ["result"]
    assert SimulateSteps.Feedback.get_fields_and_field_types() == {
        "completed_steps": "uint64", "remaining_steps": "uint64"}
