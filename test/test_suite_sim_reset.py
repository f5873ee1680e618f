"""Simulation control, the parts that need a suite of their own: a reset-all replays a fresh start bit for
bit, realtime mode serves only what makes sense there, and STATE_QUITTING ends the driver (and ``dexter up``)
cleanly."""

import time

import numpy as np
import pytest
from sensor_msgs.msg import JointState
from simulation_interfaces.msg import Result, SimulationState, SimulatorFeatures
from simulation_interfaces.srv import GetSimulationState, GetSimulatorFeatures, ResetSimulation, StepSimulation

from cli_harness import UpProcess, alive
from dexter_model import RobotModel
from dexter_testing.client import RosClient, stamp_ns
from dexter_testing.processes import NodeProcess
from dexter_testing.suite import Suite, read_q
from test_suite_replay import four_moves
from test_suite_sim_control import reset, set_state

MODEL = RobotModel.from_yaml("dexter")
NS = "/dexter"
UNSUPPORTED = Result.RESULT_FEATURE_UNSUPPORTED


def by_stamp(states):
    """Every state by its stamp (the newest of two with one stamp: a reset publishes the state it leaves at
    once, and the step after it publishes its own at the same time)."""
    return {stamp_ns(m): (tuple(m.position), tuple(m.velocity), tuple(m.effort)) for m in states}


@pytest.mark.parametrize("transmission", ["rigid", "cable"])
def test_after_a_reset_all_the_same_moves_give_the_joint_states_of_a_fresh_start(ros, transmission):
    suite = Suite(driver_params={"fast_idle_rtf": 0.0, "lockstep_timeout": 10.0, "transmission": transmission})
    client = RosClient("sim_reset_replay")
    try:
        states = client.collect(JointState, f"{NS}/joint_states", depth=200000)
        suite.wait_ready(client)
        fresh_final = four_moves(client)
        time.sleep(0.5)  # the last states on their way
        boundary = len(states)
        fresh = by_stamp(states[:boundary])
        assert reset(client, ResetSimulation.Request.SCOPE_ALL).result == Result.RESULT_OK
        replay_final = four_moves(client)
        time.sleep(0.5)
        replay = by_stamp(states[boundary:])
    finally:
        client.close()
        codes = suite.stop()
    assert set(codes.values()) == {0}, suite.output()
    assert replay_final == fresh_final
    common = fresh.keys() & replay.keys()
    assert len(common) >= 0.9 * max(len(fresh), len(replay)) and len(common) > 1000
    differing = sorted(k for k in common if fresh[k] != replay[k])
    assert not differing, f"{len(differing)} states differ, the first at {differing[0] * 1e-9:.3f} s"


def test_realtime_mode_serves_state_resets_and_refuses_what_needs_its_own_time(ros):
    """Also: the driver starts, and a state reset puts the arm, at ``initial_q`` given as a list."""
    initial_deg = MODEL.to_user(MODEL.home) + np.array([10.0, -5.0, 0.0, 5.0, 0.0, 0.0, 0.0, 0.0])
    driver = NodeProcess("dexter_driver", {"mode": "realtime", "initial_q": [float(v) for v in initial_deg]})
    client = RosClient("sim_realtime")
    try:
        client.call_until_answered(GetSimulatorFeatures, f"{NS}/get_simulator_features", timeout=60.0)
        assert np.allclose(read_q(client), initial_deg, atol=0.01)
        features = set(client.call(GetSimulatorFeatures, f"{NS}/get_simulator_features").features.features)
        assert features == {SimulatorFeatures.SIMULATION_RESET, SimulatorFeatures.SIMULATION_RESET_STATE,
                            SimulatorFeatures.SIMULATION_RESET_SPAWNED, SimulatorFeatures.SIMULATION_STATE_GETTING,
                            SimulatorFeatures.SIMULATION_STATE_SETTING}
        for state in (SimulationState.STATE_PAUSED, SimulationState.STATE_STOPPED):
            answer = set_state(client, state)
            assert answer.result == UNSUPPORTED and "realtime" in answer.error_message
        for scope in (ResetSimulation.Request.SCOPE_ALL, ResetSimulation.Request.SCOPE_TIME):
            answer = reset(client, scope)
            assert answer.result == UNSUPPORTED and "SCOPE_TIME" in answer.error_message
        answer = client.call(StepSimulation, f"{NS}/step_simulation", StepSimulation.Request(steps=1)).result
        assert answer.result == UNSUPPORTED and "realtime" in answer.error_message
        assert reset(client, ResetSimulation.Request.SCOPE_STATE).result == Result.RESULT_OK
        assert np.allclose(read_q(client), initial_deg, atol=0.01)
        state = client.call(GetSimulationState, f"{NS}/get_simulation_state").state.state
        assert state == SimulationState.STATE_PLAYING
    finally:
        client.close()
        code = driver.stop()
    assert code == 0, driver.output()


def test_quitting_shuts_the_driver_down_cleanly(ros):
    suite = Suite()
    client = RosClient("sim_quit")
    try:
        suite.wait_ready(client)
        assert set_state(client, SimulationState.STATE_QUITTING).result == Result.RESULT_OK
        driver = suite.nodes["driver"]
        deadline = time.monotonic() + 30.0
        while driver.alive() and time.monotonic() < deadline:
            time.sleep(0.1)
        assert not driver.alive(), "the driver still runs after STATE_QUITTING"
    finally:
        client.close()
        codes = suite.stop()
    assert codes["driver"] == 0, suite.output()


def test_under_dexter_up_the_driver_quitting_stops_the_suite_with_exit_0(ros):
    up = UpProcess("--fast")
    pids = up.wait_ready()
    client = RosClient("sim_quit_up")
    try:
        assert set_state(client, SimulationState.STATE_QUITTING).result == Result.RESULT_OK
        code = up.process.wait(60)
    finally:
        client.close()
        up.interrupt()
    assert code == 0, up.output()
    assert "the driver quit" in up.output() and "dexter up: stopped" in up.output()
    assert not any(alive(pid) for pid in pids.values()), "a node outlived dexter up"
