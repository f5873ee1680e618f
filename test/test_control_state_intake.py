"""The controller reads the stamp, positions and velocities of serialised joint_states as rclpy does."""

import numpy as np
import pytest
from rclpy.serialization import serialize_message
from sensor_msgs.msg import JointState

from dexter_control.state_intake import read_joint_state
from dexter_driver.servo.raw_states import JointStateBytes
from dexter_model import RobotModel

NAMES = RobotModel.from_yaml("dexter").joint_names
RNG = np.random.default_rng(2)


def message(names, frame_id, positions, velocities, efforts, stamp=(17, 123_456_789)):
    msg = JointState(name=list(names), position=list(positions), velocity=list(velocities), effort=list(efforts))
    msg.header.frame_id = frame_id
    msg.header.stamp.sec, msg.header.stamp.nanosec = stamp
    return msg


def values(count):
    return RNG.uniform(-4.0, 4.0, count).tolist()


@pytest.mark.parametrize("names, frame_id, counts", [
    (NAMES, "", (8, 8, 8)),
    (NAMES, "base_link", (8, 8, 0)),
    (["a"], "x", (1, 0, 1)),
    (["shoulder", "elbow", "a_much_longer_joint_name"], "odd", (3, 3, 3)),
    ([], "", (0, 0, 0)),
    (["j1", "j2"], "ab", (5, 2, 7)),
], ids=["the driver's", "a frame and no effort", "no velocity", "other names", "empty", "inconsistent lengths"])
def test_read_joint_state_is_what_the_message_holds(names, frame_id, counts):
    msg = message(names, frame_id, *(values(count) for count in counts))
    sample = read_joint_state(serialize_message(msg))
    assert (sample.stamp.sec, sample.stamp.nanosec) == (17, 123_456_789)
    assert sample.position.tolist() == list(msg.position)  # bit for bit
    assert sample.velocity.tolist() == list(msg.velocity)


def test_read_joint_state_reads_the_drivers_own_bytes():
    position, velocity, effort = values(8), values(8), values(8)
    sample = read_joint_state(JointStateBytes(NAMES).pack(3, 4_000_000, position, velocity, effort))
    assert (sample.stamp.sec, sample.stamp.nanosec) == (3, 4_000_000)
    assert sample.position.tolist() == position and sample.velocity.tolist() == velocity
    sample.position[0] = 0.0  # the controller's own arrays, not views of the message's bytes


def test_big_endian_bytes_are_refused():
    data = bytearray(serialize_message(message(NAMES, "", values(8), values(8), values(8))))
    data[1] = 0
    with pytest.raises(ValueError, match="little-endian"):
        read_joint_state(bytes(data))
