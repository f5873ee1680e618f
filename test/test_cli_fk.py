"""The ``dexter fk`` console command."""

import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from dexter_model import RobotModel

DEXTER = Path(sys.executable).with_name("dexter")


def run(*args):
    return subprocess.run([str(DEXTER), *args], capture_output=True, text=True, timeout=60)


def test_json_output_equals_model():
    model = RobotModel.from_yaml("dexter")
    q = [10.0, -20.0, 30.0, 40.0, -50.0, 60.0, -70.0, 80.0]
    result = run("fk", *map(str, q), "--json")
    assert result.returncode == 0, result.stderr
    out = json.loads(result.stdout)
    qr = model.from_user(q)
    np.testing.assert_allclose(out["p"], model.pose(qr), atol=1e-9)
    assert out["elbow"] == pytest.approx(np.degrees(model.elbow_angle(qr)))


def test_text_output_has_pose_and_elbow():
    result = run("fk", "0", "0", "60", "0", "60", "0", "45", "0")
    assert result.returncode == 0
    pose_line, elbow_line = result.stdout.strip().splitlines()
    np.testing.assert_allclose([float(v) for v in pose_line.split()], [529.02266, -581.505246, 0, 75, 90, 90], atol=1e-5)
    label, value = elbow_line.split()
    assert label == "elbow" and float(value) == pytest.approx(90.0, abs=1e-6)  # the documented home elbow


@pytest.mark.parametrize(
    "args, message",
    [
        (["1", "2", "3"], "exactly 8 numbers, got 3"),
        (["1", "2", "3", "4", "5", "6", "7", "x"], "'x' is not a number"),
        (["1", "2", "3", "4", "5", "6", "7", "nan"], "not a finite number"),
    ],
)
def test_bad_input_exits_2_with_reason(args, message):
    result = run("fk", *args)
    assert result.returncode == 2
    assert message in result.stderr
