"""The ``dexter ik`` command: output, JSON, batch mode and exit codes."""

import json
import math
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from dexter_cli.main import main
from dexter_model import RobotModel
from dexter_model.pose import pose_to_transform, rotation_error

DEXTER = Path(sys.executable).with_name("dexter")
HOME_POSE = ["529.02266", "-581.505246", "0", "75", "90", "90"]


@pytest.fixture(scope="module")
def model():
    return RobotModel.from_yaml("dexter")


def run_inprocess(capsys, *argv):
    """(exit code, stdout, stderr) of ``dexter`` run in this process (fast)."""
    try:
        code = main(list(argv))
    except SystemExit as stop:
        code = stop.code
    out, err = capsys.readouterr()
    return code, out, err


def run_console(*args, stdin=None):
    command = [str(DEXTER)] if DEXTER.exists() else [sys.executable, "-m", "dexter_cli.main"]
    return subprocess.run([*command, *args], input=stdin, capture_output=True, text=True, timeout=60)


def reaches(model, q_deg, p, elbow_deg=None):
    q = model.from_user(q_deg)
    assert model.within_limits(q)
    T, F = pose_to_transform(p), model.fk(q)
    assert np.linalg.norm(T[:3, 3] - F[:3, 3]) * 1000.0 < 1e-3
    assert math.degrees(np.linalg.norm(rotation_error(T[:3, :3], F[:3, :3]))) < 1e-3
    if elbow_deg is not None:
        d = (elbow_deg - math.degrees(model.elbow_angle(q)) + 180.0) % 360.0 - 180.0
        assert abs(d) < 1e-2


def test_console_text_output(model):
    result = run_console("ik", *HOME_POSE, "--elbow", "90")
    assert result.returncode == 0, result.stderr
    lines = result.stdout.strip().splitlines()
    assert len(lines) == 1
    q = [float(v) for v in lines[0].split()]
    assert len(q) == 8
    reaches(model, q, [float(v) for v in HOME_POSE], 90.0)


def test_json_pose_and_elbow(model, capsys):
    code, out, _ = run_inprocess(capsys, "ik", *HOME_POSE, "--elbow", "80", "--json")
    assert code == 0
    result = json.loads(out)
    assert set(result) == {"success", "q", "position_residual_mm", "orientation_residual_deg",
                           "elbow_residual_deg", "iterations", "time_ms", "reason"}
    assert result["success"] is True and result["reason"] == ""
    assert result["position_residual_mm"] < 1e-3 and result["elbow_residual_deg"] < 1e-3
    reaches(model, result["q"], [float(v) for v in HOME_POSE], 80.0)


def test_json_j0_fixed(model, capsys):
    code, out, _ = run_inprocess(capsys, "ik", *HOME_POSE, "--elbow", "90", "--j0", "10", "--json")
    assert code == 0
    result = json.loads(out)
    assert result["q"][0] == 10.0
    reaches(model, result["q"], [float(v) for v in HOME_POSE], 90.0)


def test_json_pose_only_has_null_elbow_residual(model, capsys):
    code, out, _ = run_inprocess(capsys, "ik", *HOME_POSE, "--json")
    assert code == 0
    assert "NaN" not in out
    result = json.loads(out)
    assert result["elbow_residual_deg"] is None
    reaches(model, result["q"], [float(v) for v in HOME_POSE])


def test_unreachable_exits_1(capsys):
    code, out, err = run_inprocess(capsys, "ik", "2000", "0", "0", "0", "0", "0", "--elbow", "0", "--json")
    assert code == 1
    result = json.loads(out)
    assert result["success"] is False and result["q"] is None
    assert result["reason"].startswith("unreachable")
    assert "unreachable" in err
    code, out, err = run_inprocess(capsys, "ik", "2000", "0", "0", "0", "0", "0")
    assert code == 1 and out == "" and "unreachable" in err


@pytest.mark.parametrize(
    "args, message",
    [
        (["1", "2", "3"], "exactly 6 numbers, got 3"),
        (["1", "2", "3", "4", "5", "x"], "'x' is not a number"),
        (["1", "2", "3", "4", "5", "inf"], "not a finite number"),
        ([*HOME_POSE, "--elbow", "nan"], "not a finite number"),
        ([*HOME_POSE, "--elbow", "abc"], "'abc' is not a number"),
        ([*HOME_POSE, "--elbow", "90", "--j0", "180"], "[-175.0, 175.0] deg"),
    ],
)
def test_bad_input_exits_2(capsys, args, message):
    code, _, err = run_inprocess(capsys, "ik", *args)
    assert code == 2
    assert message in err


def test_stdin_batch_chained_warm_starts_and_reports_bad_lines(model):
    lines = [
        {"p": [float(v) for v in HOME_POSE], "elbow": 90.0},
        {"p": [531.0, -580.0, 1.0, 75.5, 90.0, 90.0], "elbow": 90.5},
        "not json",
        {"p": [1, 2]},
        {"p": [2000, 0, 0, 0, 0, 0], "elbow": 0},
        {"p": [531.0, -580.0, 1.0, 75.5, 90.0, 90.0], "elbow": 90.5, "j0": 5},
        {"p": [531.0, -580.0, 1.0, 75.5, 90.0, 90.0], "elbow": 90.5, "j0": 200},
        {"p": [531.0, -580.0, 1.0, 75.5, 90.0, 90.0]},
    ]
    text = "\n".join(line if isinstance(line, str) else json.dumps(line) for line in lines) + "\n"
    result = run_console("ik", "--stdin", "--chain", stdin=text)
    assert result.returncode == 2, result.stderr
    out = [json.loads(line) for line in result.stdout.strip().splitlines()]
    assert len(out) == len(lines)
    assert out[0]["success"] and out[1]["success"]
    assert out[1]["iterations"] <= 4  # warm start from the line before
    reaches(model, out[1]["q"], lines[1]["p"], 90.5)
    assert set(out[2]) == {"success", "line", "error"} and out[2]["success"] is False and out[2]["line"] == 3
    assert "JSON" in out[2]["error"]
    assert out[3]["success"] is False and "6 numbers" in out[3]["error"]
    assert out[4]["success"] is False and out[4]["reason"].startswith("unreachable")
    assert out[5]["success"] and out[5]["q"][0] == 5.0
    assert out[6]["success"] is False and "[-175.0, 175.0]" in out[6]["error"]
    assert out[7]["success"] and out[7]["elbow_residual_deg"] is None


def test_stdin_unreachable_only_exits_1(capsys, monkeypatch):
    import io

    monkeypatch.setattr(sys, "stdin", io.StringIO('{"p": [2000, 0, 0, 0, 0, 0]}\n{"p": [529.02266, -581.505246, 0, 75, 90, 90]}\n'))
    code, out, _ = run_inprocess(capsys, "ik", "--stdin")
    assert code == 1
    first, second = (json.loads(line) for line in out.strip().splitlines())
    assert not first["success"] and second["success"]


def test_stdin_lines_are_solved_independently_unless_chained(capsys, monkeypatch):
    import io

    first = {"p": [531.0, -580.0, 1.0, 75.5, 90.0, 90.0], "elbow": 90.5}
    second = {"p": [535.0, -575.0, 5.0, 76.0, 90.0, 90.0], "elbow": 91.0}

    def solve(*lines, options=()):
        text = "".join(json.dumps(line) + "\n" for line in lines)
        monkeypatch.setattr(sys, "stdin", io.StringIO(text))
        code, out, _ = run_inprocess(capsys, "ik", "--stdin", *options)
        assert code == 0
        return [json.loads(line) for line in out.strip().splitlines()]

    alone = solve(second)[0]
    after_first = solve(first, second)[1]
    assert after_first["q"] == alone["q"] and after_first["iterations"] == alone["iterations"]
    # Chained, the second solve starts from the first solution: another start, another path to the pose.
    chained = solve(first, second, options=("--chain",))[1]
    assert chained["success"] and chained["q"] != alone["q"]


def test_chain_without_stdin_is_refused(capsys):
    code, _, err = run_inprocess(capsys, "ik", *HOME_POSE, "--chain")
    assert code == 2 and "--chain is for --stdin" in err
