"""pytest plugin of the Dexter tests: a private loopback DDS domain, rclpy fixtures, joint_states invariants.

Loading the plugin (``pytest_plugins`` in ``test/conftest.py``, or ``-p dexter_testing.pytest_plugin``)
sets the environment before any test module imports rclpy. An integration test is one that uses the
``ros`` fixture: from the moment rclpy starts, a :class:`~dexter_testing.invariants.JointStateMonitor`
checks every ``joint_states`` message of the session, and a test fails when a message that arrived
during its set-up or its run left the robot's limits (a message during its tear-down makes the
tear-down fail).

A test that fails keeps the logs of the processes it ran with (:class:`~dexter_testing.processes.LogWindow`:
the nodes of a module's suite, and those it started itself) in ``test-logs/<test id>/`` under the rootdir;
its failure report names the folder (section "node logs").
"""

import os
import re
import sys

from .environment import DOMAIN, TEST_DOMAINS, isolate

#: The session's private domain (set before rclpy is imported anywhere). A pytest run started from a test
#: (it inherits that test's ROS_DOMAIN_ID) never takes its parent's domain: the two sessions' monitors
#: would see each other's joint_states.
DOMAIN_ID = isolate([d for d in TEST_DOMAINS if str(d) != os.environ.get(DOMAIN)])

import pytest  # noqa: E402

#: The robot whose limits every joint_states message is checked against.
ROBOT_CONFIG = "dexter"
#: Where a failing test's node logs go, under the rootdir (one folder per test id).
LOG_FOLDER = "test-logs"
_MONITOR = pytest.StashKey()
_CHECKED = pytest.StashKey()
_LOGS = pytest.StashKey()


@pytest.fixture(scope="session")
def ros(request):
    """rclpy initialised once for the session, with the joint_states monitor; shut down at the end."""
    import rclpy

    from dexter_model import RobotModel

    from .invariants import JointStateMonitor

    rclpy.init()
    monitor = JointStateMonitor(RobotModel.from_yaml(ROBOT_CONFIG))
    request.config.stash[_MONITOR] = monitor
    yield rclpy
    del request.config.stash[_MONITOR]
    monitor.close()
    request.config.stash[_CHECKED] = dict(monitor.received)
    rclpy.try_shutdown()


@pytest.fixture(scope="session")
def joint_state_monitor(ros, request):
    """The session's :class:`~dexter_testing.invariants.JointStateMonitor`."""
    return request.config.stash[_MONITOR]


@pytest.fixture
def client(ros):
    """A fresh client node per test."""
    from .client import RosClient

    c = RosClient()
    yield c
    c.close()


def _violations(item):
    """The report of the joint_states violations received since the last check, or ""."""
    monitor = item.config.stash.get(_MONITOR, None)
    if monitor is None or "ros" not in item.fixturenames:
        return ""
    violations, more = monitor.take_new()
    return monitor.report(violations, more) if violations else ""


def _checked(item):
    """Wrap one test phase: a violation fails it, or is added to the failure it already has."""
    try:
        result = yield
    except BaseException as error:
        report = _violations(item)
        if report:
            error.add_note(report)
        raise
    report = _violations(item)
    if report:
        pytest.fail(report, pytrace=False)
    return result


def log_folder(item):
    """The folder of ``item``'s node logs: ``test-logs/`` under the rootdir, then its id made a file name."""
    return item.config.rootpath / LOG_FOLDER / re.sub(r"[^A-Za-z0-9_.-]+", "-", item.nodeid).strip("-")


@pytest.hookimpl(tryfirst=True)
def pytest_runtest_setup(item):
    """Open the test's log window before any fixture of it starts a process."""
    from .processes import LogWindow

    item.stash[_LOGS] = LogWindow()


@pytest.hookimpl(wrapper=True)
def pytest_runtest_makereport(item, call):
    """A failed phase saves the logs of the test's processes, and its report says where."""
    report = yield
    window = item.stash.get(_LOGS, None)
    if report.failed and window is not None:
        copies = window.save(log_folder(item))
        if copies:
            report.sections.append(("node logs", f"saved in {copies[0].parent}: "
                                                  + ", ".join(c.name for c in copies)))
    return report


@pytest.hookimpl(wrapper=True)
def pytest_runtest_call(item):
    return (yield from _checked(item))


@pytest.hookimpl(wrapper=True)
def pytest_runtest_teardown(item, nextitem):
    return (yield from _checked(item))


def pytest_terminal_summary(terminalreporter, exitstatus, config):
    """How many joint_states messages the invariants were checked on, per topic, and how many suites and
    driver processes the session started (``dexter up`` and the processes of other tools not counted)."""
    checked = config.stash.get(_CHECKED, None)
    if checked is not None:
        counts = ", ".join(f"{count} on {topic}" for topic, count in sorted(checked.items())) or "none"
        terminalreporter.write_line(f"joint_states invariants checked on {counts}")
        from .processes import NODE_STARTS

        suite = sys.modules.get(f"{__package__}.suite")  # not imported: no suite was started
        terminalreporter.write_line(f"suite starts: {suite.Suite.starts if suite else 0} "
                                    f"(driver processes: {NODE_STARTS['dexter_driver']})")
