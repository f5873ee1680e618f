"""Process environment every Dexter ROS process runs with."""

import os

DISCOVERY_RANGE_VARIABLE = "ROS_AUTOMATIC_DISCOVERY_RANGE"


def ensure_localhost_discovery():
    """Keep DDS discovery and data on loopback unless the user chose otherwise.

    Must run before ``rclpy.init``: the middleware reads the variable when the
    context is created.
    """
    os.environ.setdefault(DISCOVERY_RANGE_VARIABLE, "LOCALHOST")
