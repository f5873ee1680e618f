"""Test session set-up: the Dexter plugin (private loopback domain, rclpy fixtures, joint_states invariants).

Imported rather than listed in ``pytest_plugins``, which pytest refuses in a conftest below the rootdir.
"""

from dexter_testing.pytest_plugin import (  # noqa: F401
    client,
    joint_state_monitor,
    pytest_runtest_call,
    pytest_runtest_teardown,
    pytest_terminal_summary,
    ros,
)
