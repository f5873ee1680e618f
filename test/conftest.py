"""Test session set-up: DDS stays on loopback and every session gets its own domain."""

import os
import random

# Set before anything imports rclpy, so that every process started by the
# tests inherits them.
os.environ.setdefault("ROS_AUTOMATIC_DISCOVERY_RANGE", "LOCALHOST")
os.environ["ROS_DOMAIN_ID"] = str(random.SystemRandom().randint(1, 100))
