"""Simulation control through the standard simulation_interfaces, served by the driver in /dexter.

Every call goes through ROS to the running suite (fast mode): features, pause, steps, the step action,
resets of time and state, and the bad inputs, each answered with a Result that names what is wrong.
"""

import time

import numpy as np
import pytest
from action_msgs.msg import GoalStatus
from rosgraph_msgs.msg import Clock
from sensor_msgs.msg import JointState
from simulation_interfaces.action import SimulateSteps
from simulation_interfaces.msg import Result, SimulationState, SimulatorFeatures
from simulation_interfaces.srv import (GetSimulationState, GetSimulatorFeatures, ResetSimulation, SetSimulationState,
                                       StepSimulation)
from tf2_msgs.msg import TFMessage

from dexter_interfaces.srv import MoveArmQ, ReadArmQ
from dexter_model import RobotModel
from dexter_testing.client import stamp_ns, wait_until
from dexter_testing.suite import move_arm_q, read_q
from move_arm_client import ActionCaller, goal_q

MODEL = RobotModel.from_yaml("dexter")
HOME_DEG = MODEL.to_user(MODEL.home)
Q_AWAY = HOME_DEG + np.array([20.0, -10.0, 15.0, 0.0, 10.0, 0.0, -12.0, 8.0])
MAX_STEPS = 20000
SUITE_DRIVER_PARAMS = {"max_sim_steps": MAX_STEPS, "lockstep_timeout": 10.0}
NS = "/dexter"


def features(client):
    return set(client.call(GetSimulatorFeatures, f"{NS}/get_simulator_features").features.features)


def sim_state(client):
    response = client.call(GetSimulationState, f"{NS}/get_simulation_state")
    assert response.result.result == Result.RESULT_OK
    return response.state.state


def set_state(client, state):
    return client.call(SetSimulationState, f"{NS}/set_simulation_state",
                       SetSimulationState.Request(state=SimulationState(state=state)), timeout=60.0).result


def reset(client, scope=ResetSimulation.Request.SCOPE_ALL):
    return client.call(ResetSimulation, f"{NS}/reset_simulation", ResetSimulation.Request(scope=scope),
                       timeout=60.0).result


def step(client, steps):
    return client.call(StepSimulation, f"{NS}/step_simulation", StepSimulation.Request(steps=steps),
                       timeout=300.0).result


def reading(client):
    """(sim time s, q deg) of the driver's newest encoder reading."""
    answer = client.call(ReadArmQ, f"{NS}/read_arm_q")
    return float(answer.message.split("t = ")[1].split(" s")[0]), np.asarray(answer.q)


@pytest.fixture
def fresh(suite, client):
    """The suite playing, reset (SCOPE_ALL) before the test; played again after it."""
    suite.wait_ready(client)
    set_state(client, SimulationState.STATE_PLAYING)
    assert reset(client).result == Result.RESULT_OK
    yield client
    set_state(client, SimulationState.STATE_PLAYING)


def test_fast_mode_lists_every_feature_it_serves(fresh):
    assert features(fresh) == {
        SimulatorFeatures.SIMULATION_RESET, SimulatorFeatures.SIMULATION_RESET_TIME,
        SimulatorFeatures.SIMULATION_RESET_STATE, SimulatorFeatures.SIMULATION_RESET_SPAWNED,
        SimulatorFeatures.SIMULATION_STATE_GETTING, SimulatorFeatures.SIMULATION_STATE_SETTING,
        SimulatorFeatures.SIMULATION_STATE_PAUSE, SimulatorFeatures.STEP_SIMULATION_SINGLE,
        SimulatorFeatures.STEP_SIMULATION_MULTIPLE, SimulatorFeatures.STEP_SIMULATION_ACTION}
    assert sim_state(fresh) == SimulationState.STATE_PLAYING


def test_paused_time_and_stamps_stop_and_the_reads_still_answer(fresh):
    clock = fresh.collect(Clock, "/clock", depth=100000)
    states = fresh.collect(JointState, f"{NS}/joint_states", depth=100000)
    assert set_state(fresh, SimulationState.STATE_PAUSED).result == Result.RESULT_OK
    assert sim_state(fresh) == SimulationState.STATE_PAUSED
    t_paused, _ = reading(fresh)
    time.sleep(0.5)
    seen_clock, seen_states = len(clock), len(states)
    time.sleep(0.5)
    assert reading(fresh)[0] == t_paused
    assert len(clock) == seen_clock and len(states) == seen_states
    assert read_q(fresh) is not None
    assert set_state(fresh, SimulationState.STATE_PLAYING).result == Result.RESULT_OK
    wait_until(lambda: reading(fresh)[0] > t_paused + 0.1, 30.0, what="simulated time going on after play")


def test_a_step_advances_exactly_n_control_periods(fresh):
    clock = fresh.collect(Clock, "/clock", depth=100000)
    set_state(fresh, SimulationState.STATE_PAUSED)
    t0, _ = reading(fresh)
    assert step(fresh, 1).result == Result.RESULT_OK
    assert reading(fresh)[0] == pytest.approx(t0 + 0.001, abs=1e-9)
    assert step(fresh, 250).result == Result.RESULT_OK
    assert reading(fresh)[0] == pytest.approx(t0 + 0.251, abs=1e-9)
    assert sim_state(fresh) == SimulationState.STATE_PAUSED
    # /clock goes out with each state (every 4 ms): the last one at most a state period before the reading.
    end_ns = round(1e9 * (t0 + 0.251))
    wait_until(lambda: clock and end_ns - stamp_of(clock[-1]) < 4_000_000, 30.0, what="the last /clock of the steps")
    time.sleep(0.2)  # nothing later may follow
    assert 0 <= end_ns - stamp_of(clock[-1]) < 4_000_000


def stamp_of(clock_msg):
    return clock_msg.clock.sec * 1_000_000_000 + clock_msg.clock.nanosec


def test_simulate_steps_reports_progress_and_can_be_canceled(fresh):
    from rclpy.action import ActionClient

    action = ActionClient(fresh.node, SimulateSteps, f"{NS}/simulate_steps")
    assert action.wait_for_server(timeout_sec=30.0)
    set_state(fresh, SimulationState.STATE_PAUSED)
    t0, _ = reading(fresh)
    feedback = []
    future = fresh.in_spin_thread(lambda: action.send_goal_async(SimulateSteps.Goal(steps=3000),
                                                                 feedback_callback=lambda m: feedback.append(m)))
    wait_until(future.done, 30.0, what="goal response")
    result = fresh.in_spin_thread(future.result().get_result_async)
    wait_until(result.done, 120.0, what="SimulateSteps result")
    assert result.result().status == GoalStatus.STATUS_SUCCEEDED
    assert result.result().result.result.result == Result.RESULT_OK
    assert reading(fresh)[0] == pytest.approx(t0 + 3.0, abs=1e-9)
    assert feedback and all(f.feedback.completed_steps + f.feedback.remaining_steps == 3000 for f in feedback)
    assert [f.feedback.completed_steps for f in feedback] == sorted(f.feedback.completed_steps for f in feedback)

    feedback.clear()
    future = fresh.in_spin_thread(lambda: action.send_goal_async(SimulateSteps.Goal(steps=MAX_STEPS),
                                                                 feedback_callback=lambda m: feedback.append(m)))
    wait_until(future.done, 30.0, what="goal response")
    handle = future.result()
    wait_until(lambda: feedback, 30.0, what="the first feedback")
    wait_until(fresh.in_spin_thread(handle.cancel_goal_async).done, 30.0, what="cancel response")
    result = fresh.in_spin_thread(handle.get_result_async)
    wait_until(result.done, 120.0, what="the canceled goal's result")
    assert result.result().status == GoalStatus.STATUS_CANCELED
    completed = round((reading(fresh)[0] - t0 - 3.0) * 1000.0)
    assert 0 < completed < MAX_STEPS
    assert f"after {completed} of {MAX_STEPS}" in result.result().result.result.error_message
    assert sim_state(fresh) == SimulationState.STATE_PAUSED


def test_bad_input_is_refused_by_what_is_wrong_and_nothing_moves(fresh):
    before = reading(fresh)[1]
    answer = step(fresh, 5)
    assert answer.result == Result.RESULT_OPERATION_FAILED and "PLAYING" in answer.error_message
    set_state(fresh, SimulationState.STATE_PAUSED)
    t0, q0 = reading(fresh)
    answer = step(fresh, MAX_STEPS + 1)
    assert answer.result == Result.RESULT_OPERATION_FAILED and f"maximum of {MAX_STEPS}" in answer.error_message
    answer = reset(fresh, 8)
    assert answer.result == Result.RESULT_OPERATION_FAILED and "unknown scope bits 0x8" in answer.error_message
    answer = set_state(fresh, SimulationState.STATE_PAUSED)
    assert answer.result == SetSimulationState.Response.ALREADY_IN_TARGET_STATE
    assert set_state(fresh, SimulationState.STATE_STOPPED).result == Result.RESULT_OK
    t_stopped, q_stopped = reading(fresh)
    answer = set_state(fresh, SimulationState.STATE_PAUSED)
    assert answer.result == SetSimulationState.Response.INCORRECT_TRANSITION and "STOPPED" in answer.error_message
    assert sim_state(fresh) == SimulationState.STATE_STOPPED
    assert reading(fresh)[0] == t_stopped == 0.0
    assert np.array_equal(reading(fresh)[1], q_stopped)
    assert np.allclose(before, q0, atol=0.01) and np.allclose(q_stopped, HOME_DEG, atol=0.01)


def test_a_move_requested_while_paused_waits_and_a_stepped_motion_equals_a_played_one(fresh):
    """Both start stopped (paused right after a reset), from the same request; one plays, one steps in chunks."""
    mover = ActionCaller(fresh)

    def run(stepped):
        assert set_state(fresh, SimulationState.STATE_STOPPED).result == Result.RESULT_OK
        states = fresh.collect(JointState, f"{NS}/joint_states", depth=100000)
        handle, _ = mover.send(goal_q(Q_AWAY, velocity=1.0))
        result = fresh.in_spin_thread(handle.get_result_async)
        time.sleep(0.5)
        assert not result.done() and reading(fresh)[0] == 0.0  # accepted, waiting: nothing stepped
        if stepped:
            while not result.done():
                assert step(fresh, 200).result == Result.RESULT_OK
        else:
            set_state(fresh, SimulationState.STATE_PLAYING)
        wait_until(result.done, 120.0, what="the move's result")
        assert result.result().result.success, result.result().result.message
        end_ns = 1_000_000 * round(1000.0 * reading(fresh)[0])
        time.sleep(0.5)
        return {stamp_ns(m): (tuple(m.position), tuple(m.velocity), tuple(m.effort))
                for m in list(states)}, end_ns

    played, played_end = run(stepped=False)
    stepped, stepped_end = run(stepped=True)
    end = min(played_end, stepped_end)
    common = [k for k in played.keys() & stepped.keys() if k <= end]
    assert len(common) > 100
    assert all(played[k] == stepped[k] for k in common), "the stepped motion differs from the played one"


def test_a_move_requested_while_paused_between_two_states_is_accepted(fresh):
    """Paused a control step after a state (the next state is 3 steps away): the request carries that step's
    reading, which no state published yet shows; it is accepted all the same, waits, and runs once played."""
    assert set_state(fresh, SimulationState.STATE_PAUSED).result == Result.RESULT_OK
    t0, _ = reading(fresh)
    while round(1000.0 * reading(fresh)[0]) % 4 != 1:  # one control step after a published state (every 4)
        assert step(fresh, 1).result == Result.RESULT_OK
    paused_at = reading(fresh)[0]
    answer = move_arm_q(fresh, Q_AWAY, 1.0, wait=False, timeout=30.0)
    assert answer.success, answer.message
    assert reading(fresh)[0] == paused_at  # accepted while paused: nothing stepped
    assert set_state(fresh, SimulationState.STATE_PLAYING).result == Result.RESULT_OK
    wait_until(lambda: np.allclose(reading(fresh)[1], Q_AWAY, atol=0.05), 120.0, what="the arm at the goal")


def test_a_reset_ends_the_running_motion_and_returns_the_arm(fresh, suite):
    clock = fresh.collect(Clock, "/clock", depth=100000)
    tf = fresh.collect(TFMessage, "/tf", depth=1000)
    service = fresh.in_spin_thread(lambda: fresh.service(MoveArmQ, f"{NS}/move_arm_q").call_async(
        MoveArmQ.Request(q=Q_AWAY.tolist(), velocity=0.3, wait=True)))
    wait_until(lambda: reading(fresh)[0] > 0.3 and not np.allclose(reading(fresh)[1], HOME_DEG, atol=0.5),
               60.0, what="the move under way")
    assert reset(fresh).result == Result.RESULT_OK
    wait_until(service.done, 30.0, what="the move's answer")
    assert not service.result().success and "reset" in service.result().message
    t, q = reading(fresh)
    assert t < 0.5 and np.allclose(q, HOME_DEG, atol=0.01)
    n_clock = len(clock)
    wait_until(lambda: len(clock) > n_clock, 30.0, what="/clock after the reset")
    assert stamp_of(clock[-1]) < 1_000_000_000
    n_tf = len(tf)
    wait_until(lambda: len(tf) > n_tf, 30.0, what="/tf after the reset")
    assert stamp_ns(tf[-1].transforms[0]) < 1_000_000_000

    mover = ActionCaller(fresh)
    handle, _ = mover.send(goal_q(Q_AWAY, velocity=0.3))
    wait_until(lambda: not np.allclose(reading(fresh)[1], HOME_DEG, atol=0.5), 60.0, what="the goal under way")
    assert reset(fresh, ResetSimulation.Request.SCOPE_STATE).result == Result.RESULT_OK
    status, result = mover.result(handle)
    assert status == GoalStatus.STATUS_ABORTED and "reset" in result.message
    # Afterwards a move runs as usual, from the initial position.
    assert move_arm_q(fresh, Q_AWAY).success
    assert np.allclose(read_q(fresh), Q_AWAY, atol=0.05)


def test_a_state_reset_keeps_the_time_and_a_time_reset_keeps_the_arm(fresh):
    assert move_arm_q(fresh, Q_AWAY).success
    set_state(fresh, SimulationState.STATE_PAUSED)
    t_before, _ = reading(fresh)
    assert reset(fresh, ResetSimulation.Request.SCOPE_STATE).result == Result.RESULT_OK
    t_after, q = reading(fresh)
    assert t_after >= t_before > 0.5 and np.allclose(q, HOME_DEG, atol=0.01)
    set_state(fresh, SimulationState.STATE_PLAYING)
    assert move_arm_q(fresh, Q_AWAY).success
    q_away = reading(fresh)[1]
    assert reset(fresh, ResetSimulation.Request.SCOPE_TIME).result == Result.RESULT_OK
    t, q = reading(fresh)
    assert t < 0.5 and np.allclose(q, q_away, atol=0.01)
    assert move_arm_q(fresh, HOME_DEG).success


def test_spawned_alone_has_nothing_to_do(fresh):
    t0 = reading(fresh)[0]
    answer = reset(fresh, ResetSimulation.Request.SCOPE_SPAWNED)
    assert answer.result == Result.RESULT_OK and "nothing was spawned" in answer.error_message
    assert reading(fresh)[0] >= t0


def test_a_reset_ends_a_followed_trajectory_goal_aborted(fresh):
    from fjt_client import TrajectoryClient, moveit_style_trajectory

    fjt = TrajectoryClient(fresh)
    q0 = MODEL.from_user(reading(fresh)[1])
    run = fjt.send(fjt.goal(moveit_style_trajectory(MODEL.joint_names, q0, MODEL.from_user(Q_AWAY), 3.0)))
    wait_until(lambda: not np.allclose(reading(fresh)[1], HOME_DEG, atol=0.5), 60.0, what="the trajectory under way")
    assert reset(fresh, ResetSimulation.Request.SCOPE_STATE).result == Result.RESULT_OK
    run.wait()
    assert run.status == GoalStatus.STATUS_ABORTED and "reset" in run.result.error_string
    assert np.allclose(reading(fresh)[1], HOME_DEG, atol=0.01)
