"""The driver's simulation control without ROS: states, transitions, steps, resets, the loop thread's turn."""

import threading

import numpy as np
import pytest
from simulation_interfaces.msg import Result, SimulationState, SimulatorFeatures
from simulation_interfaces.srv import ResetSimulation, SetSimulationState

from dexter_driver.sim_control.control import (FAST_FEATURES, REALTIME_FEATURES, Code, Feature, Reset,
                                               SimState, SimulationControl, initial_position, reset_of)
from dexter_model import RobotModel

MODEL = RobotModel.from_yaml("dexter")
HOME_DEG = MODEL.to_user(MODEL.home)


def test_the_enums_carry_the_values_of_the_standard_messages():
    for state in SimState:
        assert getattr(SimulationState, f"STATE_{state.name}") == state.value
    for code in Code:
        owner = SetSimulationState.Response if code.value > 100 else Result
        assert getattr(owner, code.name if code.value > 100 else f"RESULT_{code.name}") == code.value
    for feature in Feature:
        assert getattr(SimulatorFeatures, feature.name) == feature.value
    assert (ResetSimulation.Request.SCOPE_TIME, ResetSimulation.Request.SCOPE_STATE,
            ResetSimulation.Request.SCOPE_SPAWNED, ResetSimulation.Request.SCOPE_ALL) == (1, 2, 4, 255)


def test_fast_mode_lists_pause_steps_and_resets_realtime_mode_only_state_resets_and_state_access():
    assert set(SimulationControl(True, 10).features()) == set(FAST_FEATURES) >= {
        Feature.SIMULATION_RESET, Feature.SIMULATION_RESET_TIME, Feature.SIMULATION_RESET_STATE,
        Feature.SIMULATION_STATE_GETTING, Feature.SIMULATION_STATE_SETTING, Feature.SIMULATION_STATE_PAUSE,
        Feature.STEP_SIMULATION_SINGLE, Feature.STEP_SIMULATION_MULTIPLE, Feature.STEP_SIMULATION_ACTION}
    realtime = set(SimulationControl(False, 10).features())
    assert realtime == set(REALTIME_FEATURES)
    assert not realtime & {Feature.SIMULATION_RESET_TIME, Feature.SIMULATION_STATE_PAUSE,
                           Feature.STEP_SIMULATION_SINGLE, Feature.STEP_SIMULATION_MULTIPLE,
                           Feature.STEP_SIMULATION_ACTION}


@pytest.mark.parametrize("scope, time, state", [(0, True, True), (255, True, True), (1, True, False),
                                                (2, False, True), (3, True, True), (6, False, True),
                                                (4, False, False)])
def test_reset_scopes(scope, time, state):
    reset, answer = reset_of(scope, fast=True)
    assert answer.ok and reset == Reset(time=time, state=state)


def test_spawned_alone_is_ok_with_nothing_to_do():
    reset, answer = reset_of(4, fast=True)
    assert answer.ok and "nothing was spawned" in answer.message


@pytest.mark.parametrize("scope, bits", [(8, "0x8"), (2 | 16, "0x10"), (128 | 1, "0x80")])
def test_an_unknown_scope_bit_is_refused_by_name(scope, bits):
    reset, answer = reset_of(scope, fast=True)
    assert reset is None and answer.code is Code.OPERATION_FAILED and bits in answer.message


def test_realtime_mode_refuses_a_time_reset_and_accepts_a_state_reset():
    for scope in (0, 1, 255):
        reset, answer = reset_of(scope, fast=False)
        assert reset is None and answer.code is Code.FEATURE_UNSUPPORTED and "realtime" in answer.message
    reset, answer = reset_of(2, fast=False)
    assert answer.ok and reset == Reset(time=False, state=True)


def test_transitions_of_the_standard():
    control = SimulationControl(True, 10)
    assert control.state is SimState.PLAYING and control.open
    assert control.set_state(SimState.PLAYING).answer.code is Code.ALREADY_IN_TARGET_STATE
    assert control.set_state(SimState.PAUSED).answer.ok and control.state is SimState.PAUSED and not control.open
    assert control.set_state(SimState.PAUSED).answer.code is Code.ALREADY_IN_TARGET_STATE
    stopped = control.set_state(SimState.STOPPED)
    assert stopped.answer.ok and stopped.reset == Reset(True, True) and control.state is SimState.STOPPED
    assert control.set_state(SimState.STOPPED).answer.code is Code.ALREADY_IN_TARGET_STATE
    refused = control.set_state(SimState.PAUSED)
    assert refused.answer.code is Code.INCORRECT_TRANSITION and "STOPPED to PAUSED" in refused.answer.message
    assert control.state is SimState.STOPPED
    assert control.set_state(SimState.PLAYING).answer.ok and control.state is SimState.PLAYING and control.open
    assert control.set_state(SimState.STOPPED).answer.ok and control.paused


@pytest.mark.parametrize("target", [SimState.NO_WORLD, SimState.LOADING_WORLD])
def test_world_states_cannot_be_set(target):
    control = SimulationControl(True, 10)
    answer = control.set_state(target).answer
    assert answer.code is Code.FEATURE_UNSUPPORTED and target.name in answer.message
    assert control.state is SimState.PLAYING


def test_an_unknown_state_is_refused_by_value():
    answer = SimulationControl(True, 10).set_state(9).answer
    assert answer.code is Code.OPERATION_FAILED and "9" in answer.message


def test_quitting_stops_the_loop_and_refuses_everything_after():
    control = SimulationControl(True, 10)
    transition = control.set_state(SimState.QUITTING)
    assert transition.answer.ok and transition.quit and not control.open
    assert control.set_state(SimState.PLAYING).answer.code is Code.INCORRECT_STATE


def test_realtime_mode_cannot_pause_stop_or_step_but_can_quit():
    control = SimulationControl(False, 10)
    for target in (SimState.PAUSED, SimState.STOPPED):
        answer = control.set_state(target).answer
        assert answer.code is Code.FEATURE_UNSUPPORTED and "realtime" in answer.message
    batch, answer = control.step(1)
    assert batch is None and answer.code is Code.FEATURE_UNSUPPORTED
    assert control.state is SimState.PLAYING and control.open
    assert control.set_state(SimState.QUITTING).quit


def test_bad_steps_are_refused_by_what_is_wrong():
    control = SimulationControl(True, 50)
    batch, answer = control.step(1)
    assert batch is None and answer.code is Code.OPERATION_FAILED and "PLAYING" in answer.message
    control.set_state(SimState.PAUSED)
    batch, answer = control.step(51)
    assert batch is None and "maximum of 50" in answer.message and "max_sim_steps" in answer.message
    batch, answer = control.step(0)
    assert batch is None and "at least 1" in answer.message
    first, answer = control.step(5)
    assert answer.ok
    batch, answer = control.step(1)
    assert batch is None and "under way" in answer.message


class FakeLoop:
    """The servo loop's side: asks for a turn before every step and counts the steps it ran."""

    def __init__(self, control):
        self.control, self.steps, self.running = control, 0, True
        self.thread = threading.Thread(target=self.run, daemon=True)
        self.thread.start()

    def run(self):
        while self.running:
            if not self.control.open and not self.control.wait_turn(lambda: self.running):
                continue
            if self.control.open:
                self.running = False  # playing: the test wanted a paused loop
                return
            self.steps += 1

    def close(self):
        self.running = False
        self.control.wake()
        self.thread.join(2.0)


def test_a_step_request_grants_exactly_its_steps_then_the_loop_waits_paused():
    done = threading.Event()
    control = SimulationControl(True, 1000, notify=done.set)
    control.set_state(SimState.PAUSED)
    loop = FakeLoop(control)
    try:
        batch, answer = control.step(7)
        assert answer.ok
        for _ in range(100):
            if batch.done:
                break
            done.wait(0.05)
            done.clear()
        assert batch.done and batch.completed == 7 and batch.remaining == 0 and loop.steps == 7
        batch, _ = control.step(3)
        while not batch.done:
            done.wait(0.05)
        assert loop.steps == 10
    finally:
        loop.close()


def test_a_step_from_stopped_leaves_the_simulation_paused():
    control = SimulationControl(True, 10)
    control.set_state(SimState.STOPPED)
    batch, answer = control.step(1)
    assert answer.ok and control.state is SimState.PAUSED


def test_a_canceled_batch_ends_after_the_step_under_way():
    control = SimulationControl(True, 1000)
    control.set_state(SimState.PAUSED)
    batch, _ = control.step(500)
    assert control.wait_turn(lambda: True)  # one step granted
    control.cancel(batch)
    assert not control.wait_turn(lambda: False)  # counts it, ends the batch, and the loop is closing
    assert batch.done and batch.canceled and batch.completed == 1 and batch.remaining == 0


def test_playing_ends_a_batch_under_way():
    control = SimulationControl(True, 1000)
    control.set_state(SimState.PAUSED)
    batch, _ = control.step(500)
    control.set_state(SimState.PLAYING)
    assert control.wait_turn(lambda: True) and batch.done and batch.completed == 0 and control.open


def test_a_job_runs_in_the_loop_thread_and_the_loop_paces_again_after_it():
    control = SimulationControl(True, 10)
    ran_in = []
    job = control.submit(lambda: ran_in.append(threading.current_thread().name) or "done")
    assert not control.open
    result = []
    thread = threading.Thread(target=lambda: result.append(control.wait_turn(lambda: True)), name="servo-loop")
    thread.start()
    thread.join(2.0)
    assert ran_in == ["servo-loop"] and job.done and job.result == "done" and result == [False] and control.open


def test_a_job_that_raises_hands_its_error_back():
    control = SimulationControl(True, 10)

    def fail():
        raise RuntimeError("no rest position")

    job = control.submit(fail)
    control.wait_turn(lambda: True)
    assert job.done and "no rest position" in str(job.error)


def test_initial_position_home_or_degrees_per_joint():
    assert np.array_equal(initial_position(MODEL, "home"), MODEL.home)
    q_deg = MODEL.to_user(MODEL.home) + 5.0
    text = ", ".join(f"{v:g}" for v in q_deg)
    assert np.allclose(initial_position(MODEL, text), MODEL.from_user(q_deg))
    assert np.allclose(initial_position(MODEL, q_deg.tolist()), MODEL.from_user(q_deg))
    assert np.allclose(initial_position(MODEL, [int(round(v)) for v in HOME_DEG]), MODEL.home, atol=1e-9)


@pytest.mark.parametrize("text, named", [("1, 2", "2 angles"), ("a, b", "home or"), ("1e6, " * 7 + "0", "J1"),
                                         ([1.0, 2.0], "2 angles")])
def test_a_bad_initial_position_is_refused_by_name(text, named):
    with pytest.raises(ValueError, match="initial_q") as error:
        initial_position(MODEL, text)
    assert named in str(error.value)
