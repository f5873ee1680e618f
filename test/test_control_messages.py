"""The controller's joint_command bytes are read back as the message they stand for.

(rclpy's own serialisation of a JointCommand is no reference byte for byte: it leaves its alignment padding,
and some bytes after the message, uninitialised.)"""

import numpy as np
import pytest
from builtin_interfaces.msg import Time
from rclpy.serialization import deserialize_message

from dexter_control.messages import CommandBytes, command_message
from dexter_control.tracking import Command
from dexter_interfaces.msg import JointCommand

RNG = np.random.default_rng(5)
HORIZON, JOINTS = 10, 8


def track(samples=HORIZON):
    return Command(0.004 * np.arange(samples), *(RNG.uniform(-3.0, 3.0, (samples, JOINTS)) for _ in range(3)))


@pytest.mark.parametrize("command", [track(), track(1), track(3), Command(hold=True),
                                     Command(hold=True, hold_position=RNG.uniform(-1.0, 1.0, JOINTS))],
                         ids=["track", "track one sample", "track three", "hold measured", "hold position"])
@pytest.mark.parametrize("stamp", [(0, 0), (12, 4_000_000), (2**31 - 1, 999_999_999)])
@pytest.mark.parametrize("motion_id", [0, 7, 2**32 - 1])
def test_command_bytes_deserialise_to_the_command_message(command, stamp, motion_id):
    packed = CommandBytes().pack(command, motion_id, *stamp)
    msg = command_message(command, motion_id, Time(sec=stamp[0], nanosec=stamp[1]))
    back = deserialize_message(packed, JointCommand)
    assert (back.motion_id, back.mode, back.stamp.sec, back.stamp.nanosec) == (motion_id, msg.mode, *stamp)
    for field in ("sample_times", "position", "velocity", "effort"):
        assert list(getattr(back, field)) == list(getattr(msg, field)), field  # bit for bit
