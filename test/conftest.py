"""Test session set-up: DDS stays on loopback and every session gets its own domain."""

import os
import random
import sys
from pathlib import Path

# Set before anything imports rclpy, so that every process started by the
# tests inherits them.
os.environ.setdefault("ROS_AUTOMATIC_DISCOVERY_RANGE", "LOCALHOST")
sys.path.insert(0, str(Path(__file__).parent))  # ros_harness
os.environ["ROS_DOMAIN_ID"] = str(random.SystemRandom().randint(1, 100))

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
    from ros_harness import RosClient

    c = RosClient()
    yield c
    c.close()
