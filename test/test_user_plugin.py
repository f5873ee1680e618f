"""The ``dexter`` pytest plugin for users' own tests, run as users run it: a plain pytest of their files
(pytest's ``pytester``, in a subprocess: the entry point loads the plugin, no conftest.py)."""

import json
import re
import subprocess
import sys
from pathlib import Path

import pytest

from sim_control import needs_driver_services

pytest_plugins = ["pytester"]

ROOT = Path(__file__).resolve().parents[1]
EXAMPLE = ROOT / "examples" / "test_dexter_arm.py"
#: The example's tests (all pass) and the ones below (two fail).
EXAMPLE_TESTS = 5

WITHOUT_THE_FIXTURE = '''
    import os
    import sys


    def test_plain(request):
        assert request.config.pluginmanager.has_plugin("dexter")
        assert "rclpy" not in sys.modules
        assert os.environ["ROS_DOMAIN_ID"] == "42"
        assert os.environ.get("ROS_AUTOMATIC_DISCOVERY_RANGE") == "SUBNET"
'''

FAILING_AND_AFTER = '''
    import numpy as np
    from sensor_msgs.msg import JointState

    from dexter_testing.client import wait_until

    HOME = [0, 0, 60, 0, 60, 0, 45, 0]
    TOPIC = "/another_arm/joint_states"


    def test_fails_after_a_move(dexter_arm):
        assert dexter_arm.move_q([20, 10, 50, 10, 40, 0, 30, 0], velocity=1.0).success
        assert False, "the user's own assertion"


    def test_a_state_outside_the_limits_fails_the_test(dexter_arm, dexter_session):
        monitor = dexter_session.monitor
        publisher = dexter_session.client.publisher(JointState, TOPIC)
        wait_until(lambda: publisher.get_subscription_count() > 0, 60, what="the monitor's subscription")
        position = np.radians(HOME)
        position[2] = np.radians(121.0)
        seen = monitor.messages_on(TOPIC)
        publisher.publish(JointState(name=[f"J{j}" for j in range(8)], position=position.tolist()))
        wait_until(lambda: monitor.messages_on(TOPIC) > seen, 60, what="the monitor's check")


    def test_left_paused(dexter_arm):
        assert dexter_arm.pause().ok
        assert dexter_arm.simulation_state() == "paused"


    def test_after_failures_and_a_pause_the_arm_is_fresh_and_playing(dexter_arm):
        np.testing.assert_allclose(dexter_arm.read_q(), HOME, atol=0.01)
        assert dexter_arm.simulation_state() == "playing"
'''


def test_the_readme_shows_the_example_file_as_it_is():
    readme = (ROOT / "README.md").read_text()
    section = readme[readme.index("## Your own integration tests"):]
    block = section[section.index("```python\n") + len("```python\n"):]
    assert block[:block.index("```")] == EXAMPLE.read_text()


def test_loading_the_plugin_imports_nothing_but_itself():
    code = ("import json, sys; import pytest; before = set(sys.modules); import dexter_testing.user_plugin; "
            "print(json.dumps(sorted(set(sys.modules) - before)))")
    result = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120)
    assert result.returncode == 0, result.stderr
    assert json.loads(result.stdout) == ["dexter_testing", "dexter_testing.user_plugin"]


def test_a_run_without_the_fixture_keeps_its_domain_and_never_imports_rclpy(pytester, monkeypatch):
    monkeypatch.setenv("ROS_DOMAIN_ID", "42")
    monkeypatch.setenv("ROS_AUTOMATIC_DISCOVERY_RANGE", "SUBNET")
    pytester.makepyfile(test_plain=WITHOUT_THE_FIXTURE)
    result = pytester.runpytest_subprocess("-q", "-p", "no:cacheprovider", timeout=120)
    result.assert_outcomes(passed=1)


@needs_driver_services
def test_each_user_test_gets_a_fresh_arm_and_a_failure_reports_the_arm(pytester):
    pytester.makepyfile(test_dexter_arm=EXAMPLE.read_text(), test_zz_failing=FAILING_AND_AFTER)
    result = pytester.runpytest_subprocess("-p", "no:cacheprovider", "-rf", timeout=600)
    text = result.stdout.str()
    result.assert_outcomes(passed=EXAMPLE_TESTS + 2, failed=2)
    assert "FAILED test_zz_failing.py::test_fails_after_a_move" in text
    assert "FAILED test_zz_failing.py::test_a_state_outside_the_limits_fails_the_test" in text
    assert "J2 = 121.000 deg outside [-120.0, 120.0] deg" in text
    # The failing test's report: the arm where the failure left it (at the move's target) and the simulation.
    section = text[text.index("dexter arm"):]
    q = re.search(r"q \[deg\]: \[([^\]]*)\]", section)
    assert q, section
    assert [float(v) for v in q.group(1).split(",")] == pytest.approx([20, 10, 50, 10, 40, 0, 30, 0], abs=0.01)
    assert "simulation: playing" in section and "p [mm, deg], elbow [deg]: [" in section
