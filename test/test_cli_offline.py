"""Parts of the ``dexter`` command that need no running suite: parsing, formatting, message definitions."""

import io
import os
import signal

import pytest

from cli_harness import dexter
from dexter_cli.common import image_size
from dexter_cli.command_line import split_ros_args
from dexter_cli.main import build_parser
from dexter_cli.msgdefs import SEPARATOR, DefinitionNotFound, field_types, full_text
from dexter_cli.progress import ProgressLine, progress_line
from dexter_cli.session import normalize_namespace
from dexter_cli.up import describe_exit, namespace_of, node_command

COMMANDS = ["up", "q", "c", "move-q", "move-c", "move-c7", "stop", "reset", "pause", "play", "step", "sim", "watch",
            "plot", "snapshot", "record", "fk", "ik"]


def test_every_command_has_help():
    choices = build_parser()._subparsers._group_actions[0].choices
    assert sorted(choices) == sorted(COMMANDS)
    for command in COMMANDS:
        result = dexter(command, "--help")
        assert result.returncode == 0 and "usage: dexter " + command in result.stdout, command


def test_progress_line_shows_percent_time_left_and_tracking_error():
    line = progress_line("move-q", 0.425, 1.234, [0.01, -0.05, 0.0], 0.08, width=10)
    assert line == "move-q [####------]  42.5%    1.23 s left (sim)  tracking error 0.050 deg (max 0.080)"
    assert "100.0%" in progress_line("move-c", 1.7, -0.1, [], 0.0)
    assert "  0.0%" in progress_line("move-c", float("nan"), 0.0, [], 0.0)


def test_progress_line_writes_nothing_when_not_a_terminal():
    stream = io.StringIO()
    line = ProgressLine(stream)
    line.show("50%")
    line.clear()
    assert stream.getvalue() == "" and not line.enabled


def test_joint_state_definition_embeds_header_and_time_once():
    text = full_text("sensor_msgs/msg/JointState")
    assert text.startswith("# This is a message that holds data")
    sections = [line for line in text.splitlines() if line.startswith("MSG: ")]
    assert sections == ["MSG: std_msgs/Header", "MSG: builtin_interfaces/Time"]
    assert text.count(SEPARATOR) == 2


def test_field_types_of_arrays_bounded_strings_and_constants():
    text = "uint8 MODE_Q=0\nfloat64[] target  # deg\ngeometry_msgs/Pose[<=3] poses\nstring<=8 name\nTime stamp\n"
    assert field_types(text, "pkg") == ["geometry_msgs/Pose", "pkg/Time"]


def test_unknown_type_has_no_definition():
    with pytest.raises(DefinitionNotFound):
        full_text("no_such_pkg/msg/Nothing")


def test_the_action_feedback_definition_is_found():
    text = full_text("dexter_interfaces/msg/MotionStatus")
    assert "float64 time_remaining" in text and "MSG: builtin_interfaces/Time" in text


def test_namespaces_and_ros_arguments():
    assert normalize_namespace("dexter/") == "/dexter" and normalize_namespace("/") == ""
    assert split_ros_args(["up", "--ros-args", "-p", "a:=1"]) == (["up"], ["-p", "a:=1"])
    assert split_ros_args(["q"]) == (["q"], None)
    assert namespace_of(["-p", "x:=1", "-r", "__ns:=/arm2"], "/dexter") == "/arm2"
    assert namespace_of(["--remap", "__ns:=/b"], None) == "/b"
    assert namespace_of(["-p", "x:=1"], "/dexter") == "/dexter"


def test_node_scripts_are_found_next_to_dexter():
    for script in ("dexter_driver", "dexter_planner", "dexter_controller"):
        command = node_command(script)
        assert os.path.basename(command[0]) == script or command[1] == "-c"


def test_exit_descriptions():
    assert describe_exit(1) == "exited with code 1"
    assert describe_exit(-signal.SIGKILL) == "was killed by signal 9 (SIGKILL)"


@pytest.mark.parametrize("text, message", [("800x", "WIDTHxHEIGHT"), ("10x600", "width 10 px outside [16, 8192]"),
                                           ("800x99999", "height 99999 px")])
def test_image_size_errors(text, message):
    import argparse

    with pytest.raises(argparse.ArgumentTypeError, match=message.replace("[", r"\[")):
        image_size(text)
    assert image_size("640X480") == (640, 480)


def test_plot_and_record_need_a_window_and_the_right_suffix(tmp_path):
    result = dexter("record", "-o", tmp_path / "x.mcap")
    assert result.returncode == 2 and "--seconds S or --during" in result.stderr
    result = dexter("plot", "-o", tmp_path / "x.jpg", "--seconds", "1")
    assert result.returncode == 2 and "must be a .png file" in result.stderr
    result = dexter("record", "-o", tmp_path / "x.mcap", "--during", "up --fast")
    assert result.returncode == 2 and "--during takes one of" in result.stderr
    result = dexter("record", "-o", tmp_path / "x.mcap", "--during", "move-q 1 2 3")
    assert result.returncode == 2 and "exactly 8 numbers, got 3" in result.stderr
    result = dexter("plot", tmp_path / "missing.mcap", "-o", tmp_path / "x.png")
    assert result.returncode == 2 and "no such recording" in result.stderr


def test_capture_counts_messages_lost_before_they_arrived():
    from dexter_cli.capture import Capture, Channel

    capture = Capture.__new__(Capture)
    single = Channel("/a", "pkg/msg/T", "", "")
    for sequence in (5, 6, 7, 10, 11, 15):
        capture._count_gap(single, sequence)
    assert single.lost == 5  # 8, 9 and 12, 13, 14
    shared = Channel("/b", "pkg/msg/T", "", "", single_publisher=False)
    for sequence in (1, 40, 2, 41):
        capture._count_gap(shared, sequence)
    assert shared.lost == 0  # two publishers: sequence numbers interleave


def test_discovery_waits_longer_only_when_part_of_the_suite_is_seen(monkeypatch):
    from dexter_cli import session as module

    monkeypatch.setattr(module, "DISCOVERY_TIMEOUT_S", 0.01)
    session = module.Session.__new__(module.Session)
    asked = []

    def never(timeout):
        asked.append(timeout)
        return False

    session.suite_visible = lambda: False
    with pytest.raises(module.SuiteNotRunning, match="dexter up"):
        session.discover(never, "service /x/read_arm_q")
    assert asked == [0.01]
    asked.clear()
    session.suite_visible = lambda: True
    answers = iter([False, True])
    session.discover(lambda timeout: asked.append(timeout) or next(answers), "service /x/read_arm_q")
    assert asked == [0.01, module.SLOW_DISCOVERY_TIMEOUT_S]
