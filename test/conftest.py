"""Test session set-up: the Dexter plugin (private DDS domain with ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST,
rclpy fixtures, joint_states invariants, the node logs of a failing test kept in test-logs/),
the lone driver and the suite that test modules share among their tests.

A module that sets no ``SUITE_DRIVER_PARAMS`` needs a fresh arm, not fresh processes: it gets the session's
one suite of the default parameters, reset (``reset_simulation``, ``SCOPE_ALL``: as if just started) before
its first test. Those modules run one after another (their tests keep their order), and the shared suite
stops before any other module's test, so that no process of another test meets it in ``/dexter``.

The plugin is imported rather than listed in ``pytest_plugins``, which pytest refuses in a conftest below
the rootdir.
"""

import os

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

#: The test modules that share the suite (a set of modules), for the session.
_SHARING = pytest.StashKey()


@pytest.fixture(scope="module")
def driver(ros):
    """The driver alone, one per module; a low idle real-time factor so that a client receives every state."""
    from dexter_testing.processes import NodeProcess

    node = NodeProcess("dexter_driver", {"mode": "fast", "fast_idle_rtf": 2.0, "allow_direct_commands": True})
    yield node
    assert node.stop() == 0, node.output()


def _own_suite_params(module):
    """The driver parameters of ``module``'s own suite, or None when it shares the session's suite.

    Under pytest-xdist every module has its own suite: a worker runs modules in an order of its own.
    """
    params = getattr(module, "SUITE_DRIVER_PARAMS", None)
    if params or os.environ.get("PYTEST_XDIST_WORKER"):
        return params or {}
    return None


def _shares_the_suite(item):
    """Whether ``item``'s module gets the shared suite: one of its tests uses this file's ``suite`` fixture
    (not one of the module's own of that name) and the module sets no driver parameters."""
    definitions = getattr(item, "_fixtureinfo", None) and item._fixtureinfo.name2fixturedefs.get("suite")
    return (bool(definitions) and definitions[-1].func.__module__ == __name__
            and _own_suite_params(item.module) is None)


def pytest_collection_modifyitems(session, config, items):
    """The modules that share the suite run one after another, from where the first of them was."""
    modules = {item.module for item in items if _shares_the_suite(item)}
    sharing = [item for item in items if getattr(item, "module", None) in modules]
    if sharing:
        first = items.index(sharing[0])
        others = [item for item in items if getattr(item, "module", None) not in modules]
        items[:] = others[:first] + sharing + others[first:]


def pytest_collection_finish(session):
    """The modules of the selected tests that share the suite."""
    session.config.stash[_SHARING] = {item.module for item in session.items if _shares_the_suite(item)}


class SharedSuite:
    """The session's suite of the default parameters (fast mode, default transmission), started when a module
    first needs it, with a client of its own for the resets."""

    def __init__(self):
        self.suite = None
        self._client = None

    def fresh(self):
        """The suite, started if it is not running, reset to a fresh start and playing."""
        from simulation_interfaces.msg import Result, SimulationState
        from simulation_interfaces.srv import ResetSimulation, SetSimulationState

        from dexter_common.topics import RESET_SIMULATION, SERVICE_QOS, SET_SIMULATION_STATE
        from dexter_testing.client import RosClient
        from dexter_testing.suite import NAMESPACE, Suite

        if self.suite is None:
            self.suite = Suite()
            self._client = RosClient("shared_suite_client", service_qos=SERVICE_QOS)
            self.suite.wait_ready(self._client)
        reset = self._client.call(ResetSimulation, f"{NAMESPACE}/{RESET_SIMULATION}",
                                  ResetSimulation.Request(scope=ResetSimulation.Request.SCOPE_ALL))
        assert reset.result.result == Result.RESULT_OK, reset.result.error_message
        play = self._client.call(SetSimulationState, f"{NAMESPACE}/{SET_SIMULATION_STATE}",
                                 SetSimulationState.Request(state=SimulationState(state=SimulationState.STATE_PLAYING)))
        assert play.result.result in (Result.RESULT_OK, SetSimulationState.Response.ALREADY_IN_TARGET_STATE), \
            play.result.error_message
        return self.suite

    def stop(self):
        """Stop the suite if it runs; every node must exit cleanly."""
        if self.suite is None:
            return
        suite, self.suite = self.suite, None
        self._client.close()
        codes = suite.stop()
        assert set(codes.values()) == {0}, suite.output()


@pytest.fixture(scope="session")
def shared_suite(ros):
    """The :class:`SharedSuite` of the session, stopped at its end if it still runs."""
    shared = SharedSuite()
    yield shared
    shared.stop()


@pytest.fixture(scope="module")
def suite(ros, request):
    """Driver (fast mode), planner and controller for the tests of a module; every node must exit cleanly.

    A module sets the driver's parameters for a suite of its own in ``SUITE_DRIVER_PARAMS`` (a dict, none by
    default). Without them the module gets the shared suite, reset to a fresh start; it stops after the
    module when the next test's module does not share it.
    """
    from dexter_testing.suite import Suite

    params = _own_suite_params(request.module)
    if params is None:
        shared = request.getfixturevalue("shared_suite")
        yield shared.fresh()
        items = request.session.items
        last = max(i for i, item in enumerate(items) if getattr(item, "module", None) is request.module)
        if last + 1 == len(items) or getattr(items[last + 1], "module", None) not in request.config.stash[_SHARING]:
            shared.stop()
        return
    s = Suite(driver_params=params)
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
