"""joint_states and /clock serialised by the servo loop are the bytes rclpy makes of the same messages."""

import random

from rclpy.serialization import deserialize_message, serialize_message
from rosgraph_msgs.msg import Clock
from sensor_msgs.msg import JointState

from dexter_driver.servo.raw_states import ClockBytes, JointStateBytes
from dexter_model import RobotModel

NAMES = RobotModel.from_yaml("dexter").joint_names


def test_joint_states_are_the_bytes_of_the_message_with_the_same_fields():
    raw = JointStateBytes(NAMES)
    rng = random.Random(3)
    for _ in range(200):
        sec, nanosec = rng.randrange(0, 2**31), rng.randrange(0, 10**9)
        values = [[rng.uniform(-10.0, 10.0) for _ in NAMES] for _ in range(3)]
        packed = raw.pack(sec, nanosec, *values)
        msg = JointState(name=list(NAMES), position=values[0], velocity=values[1], effort=values[2])
        msg.header.stamp.sec, msg.header.stamp.nanosec = sec, nanosec
        assert packed == serialize_message(msg)
        back = deserialize_message(packed, JointState)
        assert list(back.name) == list(NAMES) and back.header.stamp.nanosec == nanosec
        assert [list(back.position), list(back.velocity), list(back.effort)] == values


def test_another_arm_gets_its_own_template():
    names = ["shoulder", "elbow", "a_much_longer_joint_name_than_the_others"]
    packed = JointStateBytes(names).pack(1, 2, [0.5] * 3, [1.5] * 3, [2.5] * 3)
    msg = JointState(name=names, position=[0.5] * 3, velocity=[1.5] * 3, effort=[2.5] * 3)
    msg.header.stamp.sec, msg.header.stamp.nanosec = 1, 2
    assert packed == serialize_message(msg)


def test_clock_is_the_bytes_of_the_message():
    raw = ClockBytes()
    for sec, nanosec in [(0, 0), (12, 4_000_000), (2**31 - 1, 999_999_999)]:
        msg = Clock()
        msg.clock.sec, msg.clock.nanosec = sec, nanosec
        assert raw.pack(sec, nanosec) == serialize_message(msg)
