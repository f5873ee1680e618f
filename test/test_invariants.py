"""The joint_states invariants of every integration test: the checker, and that it fails a test."""

import subprocess
import sys
import textwrap

import numpy as np
import pytest
from sensor_msgs.msg import JointState

from dexter_model import RobotModel
from dexter_testing.invariants import joint_state_violations

MODEL = RobotModel.from_yaml("dexter")


def state(position=None, velocity=None, effort=None, names=None):
    """A JointState at home, at rest, with half the effort limit on every joint, unless told otherwise."""
    return JointState(name=list(MODEL.joint_names if names is None else names),
                      position=list(MODEL.home if position is None else position),
                      velocity=list(np.zeros(MODEL.n) if velocity is None else velocity),
                      effort=list(0.5 * MODEL.limits.effort if effort is None else effort))


def with_value(vector, joint, value):
    out = np.array(vector, dtype=float)
    out[joint] = value
    return out


def test_a_state_inside_every_limit_passes():
    assert joint_state_violations(MODEL, state()) == []
    at_limits = state(position=MODEL.limits.upper, effort=-MODEL.limits.effort)
    assert joint_state_violations(MODEL, at_limits) == []
    assert joint_state_violations(MODEL, JointState(name=MODEL.joint_names, position=list(MODEL.home))) == []


def test_a_joint_outside_its_limits_is_named_with_the_limit():
    [problem] = joint_state_violations(MODEL, state(position=with_value(MODEL.home, 3, np.radians(120.5))))
    assert problem == "position J3 = 120.500 deg outside [-120.0, 120.0] deg"
    [problem] = joint_state_violations(MODEL, state(position=with_value(MODEL.home, 0, np.radians(-176.0))))
    assert "J0 = -176.000 deg outside [-175.0, 175.0] deg" in problem


@pytest.mark.parametrize("field", ["position", "velocity", "effort"])
@pytest.mark.parametrize("value", [float("nan"), float("inf"), -float("inf")])
def test_a_non_finite_value_is_named(field, value):
    base = {"position": MODEL.home, "velocity": np.zeros(MODEL.n), "effort": np.zeros(MODEL.n)}[field]
    problems = joint_state_violations(MODEL, state(**{field: with_value(base, 5, value)}))
    assert problems == [f"J5 {field} is {value} (not finite)"]


def test_an_effort_beyond_its_limit_is_named():
    effort = with_value(0.5 * MODEL.limits.effort, 6, -6.01)
    [problem] = joint_state_violations(MODEL, state(effort=effort))
    assert problem == "J6 effort -6.010 N m beyond its limit +-6.0 N m"


def test_joints_are_matched_by_name_and_the_values_must_fit_the_names():
    names = list(reversed(MODEL.joint_names))
    position = list(reversed(with_value(MODEL.home, 1, np.radians(125.0))))
    [problem] = joint_state_violations(MODEL, state(position=position, names=names, effort=np.zeros(MODEL.n)))
    assert problem.startswith("position J1 = 125.000 deg")
    assert "not the robot's" in joint_state_violations(MODEL, state(names=MODEL.joint_names[:7]))[0]
    short = JointState(name=MODEL.joint_names, position=list(MODEL.home[:7]))
    assert joint_state_violations(MODEL, short) == ["position has 7 values for 8 joints"]


PLUGIN_TESTS = '''
    import numpy as np
    from sensor_msgs.msg import JointState

    from dexter_model import RobotModel
    from dexter_testing.client import wait_until

    MODEL = RobotModel.from_yaml("dexter")


    def publish(client, monitor, position):
        publisher = client.publisher(JointState, "/dexter/joint_states")
        wait_until(lambda: publisher.get_subscription_count() > 0, 30, what="the monitor's subscription")
        seen = monitor.messages_on("/dexter/joint_states")
        publisher.publish(JointState(name=MODEL.joint_names, position=list(position)))
        wait_until(lambda: monitor.messages_on("/dexter/joint_states") > seen, 30, what="the monitor's check")


    def test_inside(client, joint_state_monitor):
        publish(client, joint_state_monitor, MODEL.home)


    def test_outside(client, joint_state_monitor):
        position = MODEL.home.copy()
        position[2] = np.radians(121.0)
        publish(client, joint_state_monitor, position)


    def test_unit_after_outside():
        pass
'''


def test_a_state_outside_the_limits_fails_the_integration_test_that_saw_it(tmp_path):
    """A pytest run of its own with the plugin: the test whose joint_states left the limits fails, only it."""
    (tmp_path / "test_monitored.py").write_text(textwrap.dedent(PLUGIN_TESTS))
    result = subprocess.run([sys.executable, "-m", "pytest", "-q", "-p", "dexter_testing.pytest_plugin",
                             "-p", "no:cacheprovider", "-rf", str(tmp_path)],
                            cwd=tmp_path, capture_output=True, text=True, timeout=300)
    assert result.returncode == 1, result.stdout + result.stderr
    assert "1 failed, 2 passed" in result.stdout, result.stdout
    assert "FAILED test_monitored.py::test_outside" in result.stdout
    assert "J2 = 121.000 deg outside [-120.0, 120.0] deg" in result.stdout
