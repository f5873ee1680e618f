"""The closed-loop harness runs the driver's own servo cycle (dexter_testing.closed_loop): the node's fast-mode
settings, every command through the command gate, the motion's end in the motion lifecycle, and a state the
driver would wait for that no command answers is an error."""

import dataclasses

import numpy as np
import pytest

from dexter_driver.settings import DriverSettings
from dexter_model import RobotModel
from dexter_model.motion_state import MotionState
from dexter_testing.closed_loop import make_setup, plan_joint, run_move

MODEL = RobotModel.from_yaml("dexter")
GOAL_OFFSET = np.radians([3.0, -2.0, 2.0, 3.0, -2.0, 2.0, 3.0, -2.0])


@pytest.fixture
def setup():
    s = make_setup(model=MODEL)
    yield s
    s.close()


def small_move(setup):
    move = plan_joint(setup, setup.core.measurement().position + GOAL_OFFSET, 1.0)
    assert move.success, move.reason
    return move


def test_the_harness_has_the_driver_nodes_fast_mode_settings(setup):
    node = DriverSettings.from_config(MODEL.config, mode="fast")
    assert setup.core.brake_after == node.brake_after and setup.core.command_timeout == node.command_timeout
    assert setup.decimation == node.decimation == setup.driver.cycle.decimation
    assert setup.driver.gate.max_jump == pytest.approx(np.radians(node.max_command_jump_deg))


def test_each_move_is_a_motion_of_the_driver_ended_in_its_lifecycle(setup):
    lifecycle = setup.core.lifecycle
    for motion_id in (1, 2):
        trace = run_move(setup, small_move(setup), settle_s=0.1)
        assert trace.succeeded and trace.refused_commands == 0, trace.status.message
        closed = lifecycle.last_closed()
        assert (closed.motion_id, closed.state, closed.accepted) == (motion_id, MotionState.SUCCEEDED, True)
        assert not lifecycle.final_hold_owed(), "the tracker's final hold reached the core"
    assert setup.driver.drops.count() == 0 and not setup.driver.book.busy()


def test_a_state_the_driver_waits_for_that_no_command_answers_is_an_error(setup):
    update, states = setup.tracker.update, []

    def silent_after_ten_states(t, q, qd):
        states.append(t)
        command, status = update(t, q, qd)
        return (None, status) if len(states) > 10 else (command, status)

    setup.tracker.update = silent_after_ten_states
    with pytest.raises(RuntimeError, match="no command answered the state at t = .* which the driver waits for"):
        run_move(setup, small_move(setup))


def test_a_command_the_driver_drops_is_an_error(setup):
    update = setup.tracker.update

    def far_off(t, q, qd):
        command, status = update(t, q, qd)
        if command is not None and not command.hold:
            command = dataclasses.replace(command, position=command.position + np.radians(10.0))
        return command, status

    setup.tracker.update = far_off
    with pytest.raises(RuntimeError, match=r"driver dropped the command at t = .*: joint_command dropped: jump"):
        run_move(setup, small_move(setup))
