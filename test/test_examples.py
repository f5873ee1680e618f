"""Each script of examples/ against a fast-mode suite: exit codes, output in Dexter units, refusals."""

import re
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from dexter_model import RobotModel

MODEL = RobotModel.from_yaml("dexter")
HOME_DEG = MODEL.to_user(MODEL.home)

EXAMPLES = Path(__file__).resolve().parents[1] / "examples"
HOME = [f"{v:g}" for v in HOME_DEG]


def example(name, *args):
    return subprocess.run([sys.executable, str(EXAMPLES / name), *map(str, args)], capture_output=True, text=True,
                          timeout=180)


def q_line(output):
    line = next(l for l in output.splitlines() if l.startswith("q [deg] "))
    return np.array([float(v) for v in line.split()[2:]])


@pytest.fixture
def ready(suite, client):
    suite.wait_ready(client)


def test_read_examples(ready):
    result = example("read_arm_q.py")
    assert result.returncode == 0, result.stderr
    angles = [float(line.split()[1]) for line in result.stdout.splitlines()]
    np.testing.assert_allclose(angles, HOME_DEG, atol=0.01)
    assert result.stdout.splitlines()[0].startswith("J0") and result.stdout.strip().endswith("deg")
    result = example("read_arm_c.py")
    assert result.returncode == 0, result.stderr
    numbers = re.fullmatch(r"position  x (\S+)  y (\S+)  z (\S+) mm\n"
                           r"ZYZ Euler phi (\S+)  theta (\S+)  psi (\S+) deg\n"
                           r"elbow     (\S+) deg\n", result.stdout)
    assert numbers, result.stdout
    np.testing.assert_allclose([float(v) for v in numbers.groups()[:6]], MODEL.pose(MODEL.home), atol=0.05)
    assert float(numbers.group(7)) == pytest.approx(90.0, abs=0.05)


def test_move_arm_q_example_moves_and_reports_refusals(ready):
    target = [20, 10, 50, 10, 40, 0, 30, 0]
    result = example("move_arm_q.py", *target, "--velocity", "1")
    assert result.returncode == 0, result.stderr
    assert "goal reached" in result.stdout
    np.testing.assert_allclose(q_line(result.stdout), target, atol=0.01)
    result = example("move_arm_q.py", *target[:7], 130)
    assert result.returncode == 1 and "J7" in result.stderr and "[-120.0, 120.0]" in result.stderr
    assert example("move_arm_q.py", *HOME, "--velocity", "1").returncode == 0


def test_cartesian_examples(ready):
    result = example("move_arm_c.py", "--velocity", "1")
    assert result.returncode == 0, result.stderr
    assert "goal reached" in result.stdout
    result = example("move_arm_c7.py", "--velocity", "1", "--j0", "10")
    assert result.returncode == 0, result.stderr
    assert q_line(result.stdout)[0] == pytest.approx(10.0, abs=0.01)
    result = example("move_arm_c.py", 2000, 0, 0, 0, 90, 0, "--elbow", 0)
    assert result.returncode == 1 and "unreachable" in result.stderr
    assert example("move_arm_q.py", *HOME, "--velocity", "1").returncode == 0


def test_stop_example(ready):
    result = example("stop.py")
    assert result.returncode == 0, result.stderr
    assert "holding" in result.stdout


def test_action_example_prints_feedback_and_can_cancel(ready):
    result = example("move_arm_action.py", "--velocity", "1")
    assert result.returncode == 0, result.stderr
    feedback = [line for line in result.stdout.splitlines() if "s left (sim)" in line]
    assert len(feedback) >= 3 and "SUCCESS: goal reached" in result.stdout
    goal = [HOME_DEG[0] + 60.0, *HOME_DEG[1:]]
    result = example("move_arm_action.py", *goal, "--velocity", "0.5", "--cancel-at", "0.3")
    assert result.returncode == 1, result.stdout + result.stderr
    assert "ERROR_CANCELED: canceled: controlled stop, arm holding" in result.stdout
    assert q_line(result.stdout)[0] < goal[0] - 5.0
    assert example("move_arm_q.py", *HOME, "--velocity", "1").returncode == 0
