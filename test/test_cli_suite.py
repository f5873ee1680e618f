"""Every ``dexter`` sub-command that talks to the arm, as a process, against one fast-mode suite from ``dexter up``."""

import json
import re
import signal
import subprocess
import time

import numpy as np
import pytest
from sensor_msgs.msg import JointState

from cli_harness import DEXTER, UpProcess, alive, dexter, dexter_json, dexter_on_terminal, png_pixels
from dexter_interfaces.msg import MotionStatus
from dexter_model import RobotModel
from dexter_testing.client import wait_until
from dexter_testing.suite import ended, held, read_q

MODEL = RobotModel.from_yaml("dexter")
HOME_DEG = MODEL.to_user(MODEL.home)

HOME = [f"{v:g}" for v in HOME_DEG]
TARGET_Q = [20, 10, 50, 10, 40, 0, 30, 0]


@pytest.fixture(scope="module")
def up(ros):
    process = UpProcess("--fast")
    pids = process.wait_ready()
    yield process, pids
    code = process.interrupt()
    assert code == 0, process.output()
    assert "dexter up: stopped" in process.output()
    assert not any(alive(pid) for pid in pids.values()), "a node outlived dexter up"


@pytest.fixture
def suite(up):
    return up[0]


def go_home():
    result = dexter("move-q", *HOME, "--velocity", "1")
    assert result.returncode == 0, result.stderr


def test_up_reports_the_nodes_services_and_action(up):
    process, pids = up
    assert set(pids) == {"dexter_driver", "dexter_planner", "dexter_controller"}
    text = process.output()
    assert "/dexter/read_arm_q" in text and "/dexter/move_arm" in text and "Ctrl-C" in text


def test_q_and_c_read_the_arm_in_dexter_units(suite):
    result = dexter("q")
    assert result.returncode == 0, result.stderr
    np.testing.assert_allclose([float(v) for v in result.stdout.split()], HOME_DEG, atol=0.01)
    code, out, _ = dexter_json("q")
    assert code == 0 and len(out["q"]) == 8 and "encoder reading" in out["message"]
    code, out, _ = dexter_json("c")
    assert code == 0
    np.testing.assert_allclose(out["p"], MODEL.pose(MODEL.home), atol=0.05)
    assert out["elbow"] == pytest.approx(90.0, abs=0.05)
    text = dexter("c").stdout.splitlines()
    assert len(text) == 2 and len(text[0].split()) == 6 and text[1].startswith("elbow ")


def test_move_q_piped_prints_no_progress_and_reaches_the_target(suite):
    result = dexter("move-q", *TARGET_Q, "--velocity", "1")
    assert result.returncode == 0, result.stderr
    assert "\r" not in result.stdout and "left (sim)" not in result.stdout
    lines = result.stdout.strip().splitlines()
    assert lines[0].startswith("goal reached")
    np.testing.assert_allclose([float(v) for v in lines[1].split()], TARGET_Q, atol=0.01)
    code, out, _ = dexter_json("move-q", *HOME, "--velocity", "1")
    assert code == 0 and out["success"] and out["error"] == "SUCCESS" and not out["interrupted"]
    assert max(abs(e) for e in out["joint_error"]) < 0.01 and 0.0 < out["max_tracking_error_deg"] < 2.0


def test_move_q_on_a_terminal_draws_a_live_progress_line(suite):
    code, text = dexter_on_terminal("move-q", *TARGET_Q, "--velocity", "1")
    assert code == 0, text
    updates = [part for part in text.split("\r") if "left (sim)" in part]
    assert len(updates) >= 3, text
    assert "%" in updates[0] and "tracking error" in updates[0]
    assert "goal reached" in text
    go_home()


def test_cartesian_moves(suite):
    p0 = MODEL.pose(MODEL.home)
    goal = p0 + [-40.0, -50.0, 80.0, 5.0, -5.0, 5.0]
    code, out, err = dexter_json("move-c", *[f"{v:.6f}" for v in goal], "--elbow", "93", "--velocity", "1")
    assert code == 0, err
    assert out["position_error_mm"] < 0.05 and out["orientation_error_deg"] < 0.01 and out["joint_error"] == []
    code, out, err = dexter_json("move-c7", *[f"{v:.6f}" for v in p0], "--elbow", "90", "--j0", "10",
                                 "--velocity", "1")
    assert code == 0, err
    assert out["q"][0] == pytest.approx(10.0, abs=0.01)
    go_home()


@pytest.mark.parametrize("args, words", [
    (["move-q", "1", "2", "3", "4", "5", "6", "7"], ["exactly 8 numbers, got 7"]),
    (["move-q", *HOME[:7], "130"], ["J7", "[-120.0, 120.0]"]),
    (["move-q", *HOME, "--velocity", "0"], ["--velocity", "(0, 1]"]),
    (["move-q", *HOME[:7], "nan"], ["not a finite number"]),
    (["move-c7", "500", "-600", "0", "75", "90", "90", "--elbow", "90", "--j0", "200"], ["J0 limits [-175.0, 175.0]"]),
    (["move-c", "500", "-600", "0", "75", "90", "90"], ["--elbow"]),
])
def test_bad_input_exits_2_naming_the_field_and_the_limit(suite, client, args, words):
    # The arm is read through the test's own client: the command under test is the only `dexter` started.
    before = read_q(client)
    result = dexter(*args)
    assert result.returncode == 2, result.stdout + result.stderr
    assert all(w in result.stderr for w in words), result.stderr
    np.testing.assert_allclose(read_q(client), before, atol=0.005)


def test_unreachable_pose_exits_1_with_the_reason(suite):
    result = dexter("move-c", "2000", "0", "0", "0", "90", "0", "--elbow", "0")
    assert result.returncode == 1 and "unreachable" in result.stderr


def test_ctrl_c_during_move_q_stops_the_arm(suite, client):
    statuses = client.collect(MotionStatus, "/dexter/motion_status", matched=True)
    states = client.collect(JointState, "/dexter/joint_states")
    goal = [HOME_DEG[0] + 80.0, *HOME_DEG[1:]]
    process = subprocess.Popen([DEXTER, "move-q", *[f"{v:g}" for v in goal], "--velocity", "0.3"],
                               stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    wait_until(lambda: any(s.state == MotionStatus.EXECUTING and s.progress > 0.1 for s in statuses), 120,
               what="the move to run")
    try:
        process.send_signal(signal.SIGINT)
        out, err = process.communicate(timeout=60)
        assert process.returncode == 130, out + err
        assert "stopping the arm" in err and "controlled stop" in err
        ended(statuses, MotionStatus.STOPPED)
        # At rest, then held for another second of sim time.
        j0 = np.degrees(held(states, joints=[0])[:, 0])
        assert np.ptp(j0) < 0.01, "the arm did not hold after the stop"
        assert j0[-1] < goal[0] - 5.0, "the arm was not stopped short of the goal"
    finally:
        go_home()


def test_stop_answers_and_exits_0(suite):
    code, out, _ = dexter_json("stop")
    assert code == 0 and out["success"] and "holding" in out["message"]


def test_watch_streams_json_lines_and_prints_a_table(suite):
    result = dexter("watch", "--json", "--count", "3", "--rate", "10")
    assert result.returncode == 0, result.stderr
    samples = [json.loads(line) for line in result.stdout.strip().splitlines()]
    assert len(samples) == 3 and all(s["ok"] for s in samples)
    np.testing.assert_allclose(samples[-1]["q"], HOME_DEG, atol=0.01)
    assert len(samples[-1]["p"]) == 6 and samples[-1]["elbow"] == pytest.approx(90.0, abs=0.05)
    table = dexter("watch", "--count", "1").stdout
    assert "\x1b[" not in table, "a pipe got terminal escapes"
    header = next(line for line in table.splitlines() if line.strip().startswith("joint"))
    assert header.split()[1:] == [f"J{i}" for i in range(8)]
    degrees = next(line for line in table.splitlines() if line.strip().startswith("deg "))
    np.testing.assert_allclose([float(v) for v in degrees.split()[1:]], HOME_DEG, atol=0.01)
    elbow = re.search(r"elbow (-?\d+\.\d{3}) deg", table)
    assert elbow and float(elbow.group(1)) == pytest.approx(90.0, abs=0.05), table


def _not_blank(rgb):
    return float(rgb.std()) > 10.0 and len(np.unique(rgb.reshape(-1, 3), axis=0)) > 50


def test_plot_during_a_move_writes_a_png_of_the_requested_size(suite, tmp_path):
    path = tmp_path / "move.png"
    result = dexter("plot", "-o", path, "--size", "640x480", "--during", "move-q " + " ".join(map(str, TARGET_Q))
                    + " --velocity 1")
    assert result.returncode == 0, result.stderr
    assert "wrote" in result.stdout and "motion statuses" in result.stdout
    width, height, rgb = png_pixels(path)
    assert (width, height) == (640, 480) and _not_blank(rgb)
    go_home()


def test_snapshot_renders_the_current_pose(suite, tmp_path):
    path = tmp_path / "arm.png"
    result = dexter("snapshot", "-o", path, "--size", "320x240")
    assert result.returncode == 0, result.stderr
    width, height, rgb = png_pixels(path)
    assert (width, height) == (320, 240) and _not_blank(rgb)
    # The arm (orange links) is in the picture.
    orange = (rgb[:, :, 0] > 150) & (rgb[:, :, 1] > 60) & (rgb[:, :, 1] < 170) & (rgb[:, :, 2] < 80)
    assert orange.sum() > 200


def test_record_holds_every_joint_state_of_the_window(suite, client, tmp_path):
    from mcap.reader import make_reader
    from mcap_ros2.decoder import DecoderFactory

    received = client.collect(JointState, "/dexter/joint_states")
    path = tmp_path / "move.mcap"
    goal = MODEL.pose(MODEL.home) + [30.0, -40.0, 60.0, 0.0, 0.0, 0.0]
    result = dexter("record", "-o", path, "--during",
                    "move-c " + " ".join(f"{v:.6f}" for v in goal) + " --elbow 90 --velocity 1")
    assert result.returncode == 0, result.stderr
    time.sleep(0.5)
    with open(path, "rb") as stream:
        reader = make_reader(stream, decoder_factories=[DecoderFactory()])
        summary = reader.get_summary()
        assert reader.get_header().profile == "ros2"
        topics = {c.topic: c for c in summary.channels.values()}
        for name in ("/dexter/joint_states", "/dexter/motion_status", "/dexter/ee_pose", "/diagnostics"):
            assert name in topics, topics
            assert "reliability" in topics[name].metadata["offered_qos_profiles"]
            assert topics[name].metadata["topic_type_hash"].startswith("RIHS01_")
        assert all(s.encoding == "ros2msg" for s in summary.schemas.values())
        recorded = {}
        for _, _, message, decoded in reader.iter_decoded_messages(topics=["/dexter/joint_states"]):
            stamp = decoded.header.stamp.sec * 10**9 + decoded.header.stamp.nanosec
            recorded[stamp] = (list(decoded.position), list(decoded.velocity), list(decoded.effort))
        statuses = [d.state for _, _, _, d in reader.iter_decoded_messages(topics=["/dexter/motion_status"])]
    assert MotionStatus.SUCCEEDED in statuses
    first, last = min(recorded), max(recorded)
    window = [m for m in received if first <= m.header.stamp.sec * 10**9 + m.header.stamp.nanosec <= last]
    assert len(window) > 100
    missing = 0
    for m in window:
        stamp = m.header.stamp.sec * 10**9 + m.header.stamp.nanosec
        if stamp not in recorded:
            missing += 1
            continue
        assert recorded[stamp] == (list(m.position), list(m.velocity), list(m.effort))
    # Everything that reached the recorder is in the file. On a machine starved of CPU the driver's reliable
    # publisher (history depth 10) can drop messages for a reader that falls behind; the recorder finds
    # them by the gaps in the publication sequence numbers and says so. Only those may be missing.
    match = re.search(r"(\d+) message\(s\) of /dexter/joint_states were lost", result.stderr)
    reported = int(match.group(1)) if match else 0
    assert missing <= reported, f"{missing} joint states missing, {reported} reported lost: {result.stderr}"
    assert reported <= 0.25 * len(window), result.stderr
    # The same file plotted.
    png = tmp_path / "from_file.png"
    result = dexter("plot", path, "-o", png, "--size", "500x400")
    assert result.returncode == 0, result.stderr
    width, height, rgb = png_pixels(png)
    assert (width, height) == (500, 400) and _not_blank(rgb)
    go_home()


def test_record_for_seconds_with_chosen_topics(suite, tmp_path):
    path = tmp_path / "some.mcap"
    result = dexter("record", "-o", path, "--seconds", "1", "--topics", "joint_states", "/not_a_topic")
    assert result.returncode == 0, result.stderr
    assert "/dexter/joint_states" in result.stdout and "not recorded: /not_a_topic (no publisher)" in result.stderr
