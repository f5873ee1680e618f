"""``dexter reset``, ``pause``, ``play``, ``step`` and ``sim``: parsing, result codes and JSON without a suite,
then each command as a process against a fast-mode suite serving the simulation_interfaces services."""

import argparse
import json
import signal
import subprocess

import numpy as np
import pytest
from simulation_interfaces.msg import Result, SimulationState, SimulatorFeatures
from simulation_interfaces.srv import GetSimulationState, GetSimulatorFeatures, ResetSimulation, SetSimulationState

from cli_harness import DEXTER, dexter, dexter_json
from dexter_cli import sim
from dexter_cli.common import EXIT_BAD_INPUT, EXIT_FAILED, EXIT_INTERRUPTED, EXIT_OK
from dexter_cli.main import build_parser
from dexter_model import RobotModel
from dexter_testing.client import wait_until
from dexter_testing.suite import move_arm_q, read_q
from sim_control import needs_driver_services

MODEL = RobotModel.from_yaml("dexter")
HOME_DEG = MODEL.to_user(MODEL.home)
TARGET_Q = [20, 10, 50, 10, 40, 0, 30, 0]


class FakeSession:
    """Answers every call with ``answer(srv_type, request)`` and records ``(name, request, repeatable)``."""

    def __init__(self, answer):
        self.answer = answer
        self.calls = []

    def call(self, srv_type, name, request=None, timeout=30.0, repeatable=False):
        self.calls.append((name, request, repeatable))
        return self.answer(srv_type, request)


def answering(code, message=""):
    return lambda srv_type, request: srv_type.Response(result=Result(result=code, error_message=message))


def run(argv, session):
    args = build_parser().parse_args(argv)
    return args.run(args, None, session=session)


@pytest.mark.parametrize("options, scope", [
    ([], ResetSimulation.Request.SCOPE_ALL),
    (["--state"], ResetSimulation.Request.SCOPE_STATE),
    (["--time"], ResetSimulation.Request.SCOPE_TIME),
    (["--state", "--time"], ResetSimulation.Request.SCOPE_STATE | ResetSimulation.Request.SCOPE_TIME),
])
def test_reset_sends_the_scope_of_its_options(options, scope, capsys):
    session = FakeSession(answering(Result.RESULT_OK))
    assert run(["reset", *options, "--json"], session) == EXIT_OK
    name, request, repeatable = session.calls[0]
    assert name == "reset_simulation" and request.scope == scope and repeatable
    out = json.loads(capsys.readouterr().out)
    assert out == {"success": True, "result": "RESULT_OK", "result_code": Result.RESULT_OK, "message": "",
                   "scope": scope}


def test_reset_says_what_it_reset():
    assert sim.scope_text(ResetSimulation.Request.SCOPE_ALL) == "state and time"
    assert sim.scope_text(ResetSimulation.Request.SCOPE_STATE) == "state"
    assert sim.scope_text(ResetSimulation.Request.SCOPE_TIME) == "time"


@pytest.mark.parametrize("command, state", [("pause", SimulationState.STATE_PAUSED),
                                            ("play", SimulationState.STATE_PLAYING)])
def test_pause_and_play_set_the_state_and_already_there_is_done(command, state, capsys):
    session = FakeSession(answering(Result.RESULT_OK))
    assert run([command], session) == EXIT_OK
    name, request, _ = session.calls[0]
    assert name == "set_simulation_state" and request.state.state == state
    word = sim.state_names()[state]
    assert capsys.readouterr().out.strip() == word
    session = FakeSession(answering(SetSimulationState.Response.ALREADY_IN_TARGET_STATE, f"already {word}"))
    assert run([command], session) == EXIT_OK
    assert capsys.readouterr().out.strip() == f"already {word}"


@pytest.mark.parametrize("code", [Result.RESULT_FEATURE_UNSUPPORTED, Result.RESULT_NOT_FOUND,
                                  Result.RESULT_INCORRECT_STATE, Result.RESULT_OPERATION_FAILED,
                                  SetSimulationState.Response.STATE_TRANSITION_ERROR,
                                  SetSimulationState.Response.INCORRECT_TRANSITION])
def test_a_refusal_exits_1_naming_the_result_and_the_reason(code, capsys):
    name = sim.result_names()[code]
    session = FakeSession(answering(code, "the simulation is stopped"))
    assert run(["pause"], session) == EXIT_FAILED
    captured = capsys.readouterr()
    assert captured.out == ""
    assert f"pause refused ({name})" in captured.err and "is stopped" in captured.err
    assert run(["reset", "--json"], FakeSession(answering(code, "no"))) == EXIT_FAILED
    out = json.loads(capsys.readouterr().out)
    assert out == {"success": False, "result": name, "result_code": code, "message": "no",
                   "scope": ResetSimulation.Request.SCOPE_ALL}


def stepping(monkeypatch, code, message="", interrupted=False):
    """``sim.simulate_steps`` answering ``code``; returns the list of step counts it was asked for."""
    asked = []

    def simulate_steps(session, steps, stream=None):
        asked.append(steps)
        return Result(result=code, error_message=message), interrupted

    monkeypatch.setattr(sim, "simulate_steps", simulate_steps)
    return asked


def test_a_step_goes_through_the_action_and_says_how_far(monkeypatch, capsys):
    asked = stepping(monkeypatch, Result.RESULT_OK)
    assert run(["step", "250"], FakeSession(None)) == EXIT_OK
    assert asked == [250] and capsys.readouterr().out.strip() == "stepped 250 servo periods (250 ms of sim time)"
    stepping(monkeypatch, Result.RESULT_INCORRECT_STATE, "the simulation is playing: pause it first")
    assert run(["step", "5", "--json"], FakeSession(None)) == EXIT_FAILED
    out = json.loads(capsys.readouterr().out)
    assert out == {"success": False, "result": "RESULT_INCORRECT_STATE", "result_code": Result.RESULT_INCORRECT_STATE,
                   "message": "the simulation is playing: pause it first", "steps": 5}


def test_ctrl_c_during_a_step_exits_130_with_what_was_done(monkeypatch, capsys):
    stepping(monkeypatch, Result.RESULT_OK, "canceled after 120 of 5000 steps", interrupted=True)
    assert run(["step", "5000"], FakeSession(None)) == EXIT_INTERRUPTED
    assert "canceled after 120 of 5000 steps" in capsys.readouterr().err


def test_the_step_progress_line():
    assert sim.step_line(50, 150, width=8) == "step [##------] 50 of 200 servo periods"
    assert sim.step_line(0, 0, width=4) == "step [####] 0 of 0 servo periods"


@pytest.mark.parametrize("text, words", [("0", "outside [1"), ("-3", "outside [1"), ("2.5", "whole number"),
                                         ("x", "whole number"), (str(2 ** 64), "outside [1")])
def test_a_bad_step_count_is_bad_input(text, words):
    with pytest.raises(argparse.ArgumentTypeError, match=words.replace("[", r"\[")):
        sim.step_count(text)
    result = dexter("step", text)
    assert result.returncode == EXIT_BAD_INPUT and words in result.stderr


def test_sim_prints_the_state_and_the_features_by_name(capsys):
    features = [SimulatorFeatures.SIMULATION_RESET, SimulatorFeatures.STEP_SIMULATION_ACTION]

    def answer(srv_type, request):
        if srv_type is GetSimulatorFeatures:
            return GetSimulatorFeatures.Response(features=SimulatorFeatures(features=features, custom_info="fast"))
        return GetSimulationState.Response(state=SimulationState(state=SimulationState.STATE_PAUSED),
                                           result=Result(result=Result.RESULT_OK))

    session = FakeSession(answer)
    assert run(["sim"], session) == EXIT_OK
    assert capsys.readouterr().out.splitlines() == [
        "state paused", "features SIMULATION_RESET STEP_SIMULATION_ACTION", "fast"]
    assert {name for name, _, _ in session.calls} == {"get_simulator_features", "get_simulation_state"}
    assert run(["sim", "--json"], session) == EXIT_OK
    out = json.loads(capsys.readouterr().out)
    assert out["state"] == "paused" and out["state_code"] == SimulationState.STATE_PAUSED
    assert out["features"] == ["SIMULATION_RESET", "STEP_SIMULATION_ACTION"] and out["feature_codes"] == features
    assert out["success"] and out["custom_info"] == "fast"


def test_every_result_code_has_a_name_and_an_exit_code():
    codes = [getattr(Result, n) for n in dir(Result) if n.startswith("RESULT_")]
    codes += [SetSimulationState.Response.ALREADY_IN_TARGET_STATE, SetSimulationState.Response.STATE_TRANSITION_ERROR,
              SetSimulationState.Response.INCORRECT_TRANSITION]
    assert set(sim.result_names()) == set(codes)
    done = {c for c in codes if sim.exit_code(c) == EXIT_OK}
    assert done == {Result.RESULT_OK, SetSimulationState.Response.ALREADY_IN_TARGET_STATE}
    assert all(sim.exit_code(c) == EXIT_FAILED for c in set(codes) - done)


# --- against a suite ----------------------------------------------------------------------------------------

def set_state(client, state):
    return client.call(SetSimulationState, "/dexter/set_simulation_state",
                       SetSimulationState.Request(state=SimulationState(state=state))).result


def reading_time_s(client):
    """Sim time of the driver's newest encoder reading (read_arm_q's message), s."""
    from dexter_interfaces.srv import ReadArmQ

    return float(client.call(ReadArmQ, "/dexter/read_arm_q").message.split("t = ")[1].split(" s")[0])


@pytest.fixture
def playing(suite, client):
    """A suite whose simulation plays, with the arm fresh, also after a test that paused it."""
    suite.wait_ready(client)
    yield client
    assert sim.done(set_state(client, SimulationState.STATE_PLAYING).result)
    reset = client.call(ResetSimulation, "/dexter/reset_simulation",
                        ResetSimulation.Request(scope=ResetSimulation.Request.SCOPE_ALL))
    assert reset.result.result == Result.RESULT_OK


@needs_driver_services
def test_sim_lists_the_fast_mode_features_and_the_state(playing):
    code, out, err = dexter_json("sim")
    assert code == EXIT_OK, err
    assert out["state"] == "playing"
    assert {"SIMULATION_RESET", "SIMULATION_RESET_TIME", "SIMULATION_RESET_STATE", "SIMULATION_STATE_GETTING",
            "SIMULATION_STATE_SETTING", "SIMULATION_STATE_PAUSE", "STEP_SIMULATION_SINGLE",
            "STEP_SIMULATION_MULTIPLE", "STEP_SIMULATION_ACTION"} <= set(out["features"])
    text = dexter("sim")
    assert text.returncode == EXIT_OK and text.stdout.startswith("state playing\nfeatures SIMULATION_RESET")


@needs_driver_services
def test_reset_brings_the_arm_back_home(playing):
    assert move_arm_q(playing, TARGET_Q).success
    np.testing.assert_allclose(read_q(playing), TARGET_Q, atol=0.01)
    result = dexter("reset")
    assert result.returncode == EXIT_OK and result.stdout.strip() == "reset: state and time", result.stderr
    np.testing.assert_allclose(read_q(playing), HOME_DEG, atol=0.01)
    code, out, err = dexter_json("reset", "--state")
    assert code == EXIT_OK and out["success"] and out["result"] == "RESULT_OK", err
    assert out["scope"] == ResetSimulation.Request.SCOPE_STATE
    result = dexter("reset", "--time")
    assert result.returncode == EXIT_OK and result.stdout.strip() == "reset: time", result.stderr


@needs_driver_services
def test_pause_step_and_play(playing):
    assert dexter("pause").stdout.strip() == "paused"
    again = dexter("pause")
    assert again.returncode == EXIT_OK and again.stdout.strip() == "already paused"
    code, out, _ = dexter_json("sim")
    assert code == EXIT_OK and out["state"] == "paused"
    paused_at = reading_time_s(playing)
    code, out, err = dexter_json("step", 250)
    assert code == EXIT_OK and out["success"] and out["steps"] == 250, err
    assert reading_time_s(playing) == pytest.approx(paused_at + 0.25, abs=1e-9)
    assert dexter("step", 1).stdout.strip() == "stepped 1 servo periods (1 ms of sim time)"
    assert dexter("play").stdout.strip() == "playing"
    refused = dexter("step", 10)
    assert refused.returncode == EXIT_FAILED and "dexter: step refused (" in refused.stderr, refused.stderr


@needs_driver_services
def test_ctrl_c_during_a_step_cancels_it_and_the_simulation_stays_paused(playing):
    assert set_state(playing, SimulationState.STATE_PAUSED).result == Result.RESULT_OK
    paused_at = reading_time_s(playing)
    process = subprocess.Popen([DEXTER, "step", "90000"], stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    wait_until(lambda: reading_time_s(playing) > paused_at, 60, what="the first steps")
    process.send_signal(signal.SIGINT)
    _, err = process.communicate(timeout=60)
    assert process.returncode == EXIT_INTERRUPTED and "canceled after" in err, err
    assert reading_time_s(playing) < paused_at + 90.0
    state = playing.call(GetSimulationState, "/dexter/get_simulation_state").state.state
    assert state == SimulationState.STATE_PAUSED


def test_without_a_suite_a_command_exits_3():
    result = dexter("reset", "--ns", "/no_arm_here")
    assert result.returncode == 3 and "dexter up" in result.stderr
