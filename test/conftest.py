"""Test session set-up: the Dexter plugin (private DDS domain with ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST,
rclpy fixtures, joint_states invariants, the node logs of a failing test kept in test-logs/),
the lone driver and the suite that test modules share among their tests.

The plugin is imported rather than listed in ``pytest_plugins``, which pytest refuses in a conftest below
the rootdir.
"""

import pytest

from dexter_testing.pytest_plugin import (  # noqa: F401
    client,
    joint_state_monitor,
    pytest_runtest_call,
    pytest_runtest_makereport,
    pytest_runtest_setup,
    pytest_runtest_teardown,
    pytest_terminal_summary,
    ros,
)


@pytest.fixture(scope="module")
def driver(ros):
    """The driver alone, one per module; a low idle real-time factor so that a client receives every state."""
    from dexter_testing.processes import NodeProcess

    node = NodeProcess("dexter_driver", {"mode": "fast", "fast_idle_rtf": 2.0, "allow_direct_commands": True})
    yield node
    assert node.stop() == 0, node.output()


@pytest.fixture(scope="module")
def suite(ros, request):
    """Driver (fast mode), planner and controller, one suite per module; every node must exit cleanly.

    A module sets the driver's parameters for its suite in ``SUITE_DRIVER_PARAMS`` (a dict, none by default).
    """
    from dexter_testing.suite import Suite

    s = Suite(driver_params=getattr(request.module, "SUITE_DRIVER_PARAMS", None))
    yield s
    codes = s.stop()
    assert set(codes.values()) == {0}, s.output()


@pytest.fixture(autouse=True)
def driver_at_home(request):
    """A test of a module's lone driver starts with the arm held at home, whatever the one before it left."""
    if "driver" not in request.fixturenames:
        return
    from sensor_msgs.msg import JointState

    from dexter_interfaces.srv import ReadArmQ
    from dexter_model import RobotModel
    from dexter_testing.suite import servo_to

    client = request.getfixturevalue("client")
    states = client.collect(JointState, "/dexter/joint_states")
    client.call_until_answered(ReadArmQ, "/dexter/read_arm_q")  # the driver may have just started
    servo_to(client, states, RobotModel.from_yaml("dexter").home)
