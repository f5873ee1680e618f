"""The transport floor of bench_suite_rtf: a bare state -> command exchange, the controller's command size."""

from rclpy.serialization import deserialize_message, serialize_message

from dexter_driver.servo.raw_states import JointStateBytes
from dexter_interfaces.msg import JointCommand
from dexter_model import RobotModel
from dexter_testing import transport_floor

CONFIG = RobotModel.from_yaml("dexter").config


def test_the_command_has_the_size_of_the_controllers():
    names, horizon = transport_floor.command_sizes()
    msg = transport_floor.command_message(names, horizon)
    assert horizon == CONFIG["controller"]["horizon_samples"] and len(names) == 8
    assert len(msg.sample_times) == horizon
    assert len(msg.position) == len(msg.velocity) == len(msg.effort) == horizon * len(names)


def test_a_raw_answer_carries_the_stamp_of_the_raw_state_it_answers():
    names, horizon = transport_floor.command_sizes()
    template = bytearray(serialize_message(transport_floor.command_message(names, horizon)))
    state = JointStateBytes(names).pack(12, 345_678_901, [0.0] * 8, [0.0] * 8, [0.0] * 8)
    command = deserialize_message(transport_floor.answer(template, state), JointCommand)
    assert (command.stamp.sec, command.stamp.nanosec) == (12, 345_678_901)
    assert transport_floor.raw_stamp_ns(state) == 12_345_678_901
    assert transport_floor.raw_stamp_ns(serialize_message(command)) == 12_345_678_901
    assert len(command.position) == horizon * len(names)


def test_both_paths_answer_every_state():
    for path in ("raw", "executor"):
        # Budgets, not measures: a round counts as lost only after 30 s, however loaded the machine.
        ping, echo = transport_floor.measure(path, rounds=50, warm_up=5, timeout_s=120.0, round_timeout_s=30.0)
        assert (ping["rounds"], ping["lost"]) == (50, 0), ping
        assert echo["answered"] == 55, echo
        assert 0.0 < ping["round_trip_us"]["median"] <= ping["round_trip_us"]["p90"]
