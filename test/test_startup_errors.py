"""Start-up errors that a user meets first: a missing configuration file, a GUI without a display."""

import os
import subprocess
import sys
from pathlib import Path

import pytest

from dexter_driver.hardware.display import display_problem, require_display
from dexter_model import RobotModel, config_path

BIN = Path(sys.executable).parent


def test_a_missing_config_path_is_named_as_given():
    with pytest.raises(FileNotFoundError) as error:
        config_path("/nonexistent.yaml")
    assert str(error.value) == "configuration file not found: /nonexistent.yaml"


def test_an_unknown_config_name_lists_the_installed_ones():
    with pytest.raises(FileNotFoundError) as error:
        RobotModel.from_yaml("no_such_arm")
    assert "no_such_arm.yaml" in str(error.value)
    assert "installed: " in str(error.value) and "dexter" in str(error.value) and "scara" in str(error.value)


def test_a_config_path_without_suffix_is_a_path(tmp_path):
    with pytest.raises(FileNotFoundError, match="configuration file not found: .*/arm$"):
        config_path(str(tmp_path / "arm"))


def test_no_display_is_reported_before_pybullet_is_asked():
    assert display_problem({}) == "DISPLAY is not set (no X server to open a window on)"
    # A display number nobody serves: libX11 cannot connect.
    assert "cannot connect to the X server of DISPLAY=:4711" in display_problem({"DISPLAY": ":4711"})
    with pytest.raises(RuntimeError, match="needs a display.*dexter snapshot"):
        require_display({})


def run_driver(*params):
    env = {k: v for k, v in os.environ.items() if k != "DISPLAY"}
    args = [str(BIN / "dexter_driver"), "--ros-args"]
    for p in params:
        args += ["-p", p]
    return subprocess.run(args, env=env, capture_output=True, text=True, timeout=60)


def test_driver_with_gui_and_no_display_says_a_display_is_needed():
    result = run_driver("gui:=true", "mode:=fast")
    assert result.returncode == 1
    assert "gui:=true needs a display: DISPLAY is not set" in result.stderr
    assert "dexter snapshot" in result.stderr
    assert "cannot connect to X server" not in result.stdout + result.stderr  # PyBullet was never asked


def test_driver_with_a_missing_config_file_names_it():
    result = run_driver("config:=/nonexistent.yaml")
    assert result.returncode == 1
    assert "configuration file not found: /nonexistent.yaml" in result.stderr
    assert ".yaml.yaml" not in result.stderr
