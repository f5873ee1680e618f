"""The harness of the tests and benchmarks stays out of the product: no package of the suite imports it."""

import ast
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
PRODUCT = ["dexter_model", "dexter_common", "dexter_driver", "dexter_planner", "dexter_control", "dexter_cli"]


def imported_modules(path):
    """Top-level names of every module ``path`` imports."""
    names = set()
    for node in ast.walk(ast.parse(path.read_text(), str(path))):
        if isinstance(node, ast.Import):
            names.update(alias.name.split(".")[0] for alias in node.names)
        elif isinstance(node, ast.ImportFrom) and node.level == 0 and node.module:
            names.add(node.module.split(".")[0])
    return names


@pytest.mark.parametrize("package", PRODUCT)
def test_no_product_package_imports_dexter_testing(package):
    files = sorted((ROOT / package).rglob("*.py"))
    assert files, f"{package} has no Python files"
    offenders = [str(f.relative_to(ROOT)) for f in files if "dexter_testing" in imported_modules(f)]
    assert offenders == []


#: The cores that DESIGN keeps apart from ROS: the math, the emulated hardware, the servo cycle, the motion
#: lifecycle, the simulation control's state machine, the controller's laws and pairing, the planner.
ROS_FREE = ["dexter_model", "dexter_driver.hardware.core", "dexter_driver.hardware.lifecycle",
            "dexter_driver.servo.servo_cycle", "dexter_driver.servo.lockstep", "dexter_driver.motions.goal_run",
            "dexter_driver.sim_control.control", "dexter_control.tracking", "dexter_control.laws",
            "dexter_control.pairing", "dexter_control.plausibility", "dexter_planner.planning"]


def test_the_ros_free_cores_import_no_rclpy():
    import subprocess
    import sys

    program = ("import importlib, sys\n"
               f"for name in {ROS_FREE!r}:\n"
               "    importlib.import_module(name)\n"
               "print(sorted(m for m in sys.modules if m == 'rclpy' or m.startswith('rclpy.')))\n")
    result = subprocess.run([sys.executable, "-c", program], capture_output=True, text=True, timeout=120, cwd="/")
    assert result.returncode == 0, result.stderr
    assert result.stdout.strip().splitlines()[-1] == "[]", result.stdout
