"""pytest plugin of the Dexter tests: a private loopback DDS domain and the rclpy fixtures.

Loading the plugin (imported by ``test/conftest.py``, or ``-p dexter_testing.pytest_plugin``)
sets the environment before any test module imports rclpy.
"""

from .environment import TEST_DOMAINS, isolate

#: The session's private domain (set before rclpy is imported anywhere).
DOMAIN_ID = isolate(TEST_DOMAINS)

import pytest  # noqa: E402


@pytest.fixture(scope="session")
def ros():
    """rclpy initialised once for the whole session; shut down at the end."""
    import rclpy

    rclpy.init()
    yield rclpy
    rclpy.try_shutdown()


@pytest.fixture
def client(ros):
    """A fresh client node per test."""
    from .client import RosClient

    c = RosClient()
    yield c
    c.close()
