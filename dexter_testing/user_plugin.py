"""pytest plugin for users' own integration tests against the emulated Dexter: the ``dexter_arm`` fixture.

Installed with the package (entry point ``pytest11``, name ``dexter``): a plain ``pytest`` finds it. A test
that asks for ``dexter_arm`` gets the arm of one fast-mode suite (driver, planner, controller) started once
per session on a private loopback domain, reset (``SCOPE_ALL``: as a fresh start) and playing, as a
:class:`~dexter_testing.user_arm.DexterArm`. The test fails when a ``joint_states`` message that arrived
during it (set-up, run or tear-down) left the robot's limits; a failing test's report shows the arm's state
(section "dexter arm").

Loading the plugin costs a run that does not use the fixture nothing: this module imports only pytest, and
rclpy, the suite and the private domain (``ROS_DOMAIN_ID``, ``ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST`` in
``os.environ``) come when a test first asks for the fixture; the environment is given back at the end.
"""

import pytest

#: The fixture that makes a test one of the plugin's.
ARM_FIXTURE = "dexter_arm"
_SESSION = pytest.StashKey()


@pytest.fixture(scope="session")
def dexter_driver_params():
    """The driver's ROS parameters for the session's suite (none; it runs in fast mode whatever they say).

    Override it in a ``conftest.py`` to set others, e.g. ``{"initial_q": [...]}``.
    """
    return {}


@pytest.fixture(scope="session")
def dexter_session(request, dexter_driver_params):
    """The session's suite (:class:`~dexter_testing.user_arm.ArmSession`); every node must exit cleanly."""
    from .user_arm import ArmSession

    session = ArmSession(dexter_driver_params)
    request.config.stash[_SESSION] = session
    yield session
    output = session.suite.output()
    codes = session.close()
    assert set(codes.values()) == {0}, f"exit codes {codes}\n{output}"


@pytest.fixture
def dexter_arm(dexter_session):
    """The arm, reset to a fresh start and playing (:class:`~dexter_testing.user_arm.DexterArm`)."""
    dexter_session.arm.reset()
    return dexter_session.arm


def _is_arm_test(item):
    return ARM_FIXTURE in getattr(item, "fixturenames", ())


@pytest.hookimpl(wrapper=True)
def pytest_runtest_makereport(item, call):
    """Each phase of a test of the arm: a joint_states violation that arrived meanwhile fails it (or is added to
    its failure), and a failed phase reports the arm's state (section "dexter arm")."""
    report = yield
    session = item.config.stash.get(_SESSION, None)
    if session is None or not _is_arm_test(item):
        return report
    violations = session.monitor.new_report()
    if violations and report.failed:
        report.sections.append(("joint_states", violations))
    elif violations:
        report.outcome, report.longrepr = "failed", violations
    if report.failed:
        report.sections.append(("dexter arm", session.arm.describe()))
    return report
