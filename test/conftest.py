"""Test session set-up: the Dexter plugin (private loopback domain, rclpy fixtures).

Imported rather than listed in ``pytest_plugins``, which pytest refuses in a conftest below the rootdir.
"""

from dexter_testing.pytest_plugin import client, ros  # noqa: F401
