"""``dexter`` without a suite (exit code 3, how to start it) and ``dexter up`` when a node dies."""

import os
import signal
import time

import pytest

from cli_harness import UpProcess, alive, dexter
from dexter_cli.session import DISCOVERY_TIMEOUT_S
from dexter_testing.client import wait_until


@pytest.mark.parametrize("args", [
    ["q"], ["c", "--json"], ["stop"], ["move-q", "0", "0", "60", "0", "60", "0", "45", "0"],
    ["watch", "--count", "1"], ["snapshot", "-o", "/tmp/never.png"],
    ["record", "-o", "/tmp/never.mcap", "--seconds", "1"], ["plot", "-o", "/tmp/never.png", "--seconds", "1"],
])
def test_without_a_suite_commands_exit_3_and_say_how_to_start_it(args):
    started = time.monotonic()
    result = dexter(*args, "--ns", "/nobody_here")
    elapsed = time.monotonic() - started
    assert result.returncode == 3, result.stdout + result.stderr
    assert "no Dexter suite answers" in result.stderr and "dexter up" in result.stderr and "make run" in result.stderr
    assert "/nobody_here/" in result.stderr
    # Each command waits at most DISCOVERY_TIMEOUT_S (3 s) for the suite; with Python's start-up that is
    # about 3.5 s on an idle machine. The bound here only catches a command that hangs: a loaded
    # machine stretches start-up, and tests must not depend on the wall clock.
    assert DISCOVERY_TIMEOUT_S <= 3.0
    assert elapsed < 20.0, f"took {elapsed:.1f} s"


def test_up_exits_non_zero_naming_the_node_that_died(ros):
    process = UpProcess("--fast", "--ns", "/crash")
    try:
        pids = process.wait_ready()
        assert "/crash/read_arm_q" in process.output()
        os.kill(pids["dexter_controller"], signal.SIGKILL)
        code = process.process.wait(60)
    finally:
        if process.process.poll() is None:
            process.interrupt()
    assert code == 1, process.output()
    assert "dexter_controller" in process.output() and "killed by signal 9 (SIGKILL)" in process.output()
    wait_until(lambda: not any(alive(pid) for pid in pids.values()), 30, what="the other nodes to stop")


def test_up_passes_ros_args_to_every_node(ros):
    # A configuration file that does not exist: every node refuses it, the first to exit is named.
    process = UpProcess("--ns", "/badconfig", "--timeout", "30", "--ros-args", "-p", "config:=/nonexistent.yaml")
    code = process.process.wait(90)
    text = process.output()
    assert code == 1, text
    assert "configuration file not found: /nonexistent.yaml" in text
    assert "exited with code 1" in text


def test_ros_args_are_refused_by_other_commands():
    result = dexter("q", "--ros-args", "-p", "x:=1")
    assert result.returncode == 2 and "--ros-args is for `dexter up` only" in result.stderr
