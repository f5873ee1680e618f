"""The motion states and error codes of dexter_model equal the constants of the MotionStatus message."""

from dexter_interfaces.msg import MotionStatus

from dexter_model.motion_state import TERMINAL_STATES, ErrorCode, MotionState

STATE_CONSTANTS = ("ACCEPTED", "EXECUTING", "SUCCEEDED", "ABORTED", "PREEMPTED", "STOPPED", "REJECTED")


def message_constants(prefix_filter):
    return {name: value for name, value in vars(MotionStatus).items()
            if name.isupper() and not name.startswith("_") and isinstance(value, int) and prefix_filter(name)}


def test_every_message_state_is_a_motion_state_of_the_same_value():
    constants = message_constants(lambda name: name in STATE_CONSTANTS)
    assert set(constants) == set(STATE_CONSTANTS)
    for name, value in constants.items():
        assert MotionState[name] == value
    wire = {s for s in MotionState if s != MotionState.PENDING}
    assert {s.name for s in wire} == set(STATE_CONSTANTS)


def test_every_message_error_code_is_an_error_code_of_the_same_value():
    constants = message_constants(lambda name: name not in STATE_CONSTANTS)
    assert set(constants) == {code.name for code in ErrorCode}
    for name, value in constants.items():
        assert ErrorCode[name] == value


def test_terminal_states():
    assert TERMINAL_STATES == {MotionState.SUCCEEDED, MotionState.ABORTED, MotionState.PREEMPTED,
                               MotionState.STOPPED, MotionState.REJECTED}
    assert not MotionState.PENDING.terminal and not MotionState.EXECUTING.terminal
    assert MotionState.REJECTED.terminal
