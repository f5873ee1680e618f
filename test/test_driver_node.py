"""The driver node through ROS: started from its console script in fast mode."""

import numpy as np
import pytest
from diagnostic_msgs.msg import DiagnosticArray
from sensor_msgs.msg import JointState
from std_srvs.srv import Trigger

from dexter_interfaces.msg import JointCommand
from dexter_interfaces.srv import MoveArmC, MoveArmQ, ReadArmC, ReadArmQ
from dexter_model import RobotModel
from dexter_testing.client import stamp_s, wait_until
from dexter_testing.suite import servo_command

MODEL = RobotModel.from_yaml("dexter")
HOME_DEG = MODEL.to_user(MODEL.home)


@pytest.fixture
def states(driver, client):
    received = client.collect(JointState, "/dexter/joint_states")
    wait_until(lambda: len(received) > 5, 30, what="joint_states")
    return received


def wait_sim_time(states, seconds, timeout=60):
    start = stamp_s(states[-1])
    wait_until(lambda: stamp_s(states[-1]) >= start + seconds, timeout, what=f"{seconds} s of sim time")


def test_read_arm_q_returns_home(states, client):
    response = client.call(ReadArmQ, "/dexter/read_arm_q")
    assert response.success
    np.testing.assert_allclose(response.q, HOME_DEG, atol=0.01)


def test_read_arm_c_is_fk_of_read_arm_q(states, client):
    q = MODEL.from_user(client.call(ReadArmQ, "/dexter/read_arm_q").q)
    c = client.call(ReadArmC, "/dexter/read_arm_c")
    assert c.success
    np.testing.assert_allclose(c.p, MODEL.pose(q), atol=0.01)  # the arm may move a count in between
    assert c.elbow == pytest.approx(np.degrees(MODEL.elbow_angle(q)), abs=0.01)


def test_holds_home_under_gravity_for_five_seconds(states):
    first = len(states)
    wait_sim_time(states, 5.1)
    window = np.array([m.position for m in states[first:]])
    stamps = np.array([stamp_s(m) for m in states[first:]])
    # Watched throughout the five seconds (no gap in what arrived), and at home all along.
    assert stamps[-1] - stamps[0] >= 5.0 and np.diff(stamps).max() <= 0.1
    assert np.abs(np.degrees(window) - HOME_DEG).max() < 0.05


def test_joint_states_arrive_at_250_hz_of_sim_time(states):
    wait_sim_time(states, 1.0)
    stamps = np.array([stamp_s(m) for m in states[-200:]])
    np.testing.assert_allclose(np.diff(stamps), 0.004, atol=1e-9)
    last = states[-1]
    assert list(last.name) == MODEL.joint_names
    assert len(last.position) == len(last.velocity) == len(last.effort) == 8


def test_step_on_joint_command_is_tracked_to_the_pid_spec(states, client):
    joint = 3
    start = np.array(states[-1].position)
    target = start.copy()
    target[joint] += np.radians(5.0)
    first = len(states)
    servo_command(client, states, target)
    wait_sim_time(states, 1.5)
    trace = [(stamp_s(m), m.position[joint]) for m in states[first:]]
    moved = [k for k, (_, q) in enumerate(trace) if abs(q - start[joint]) > 1e-4]
    t0 = trace[moved[0] - 1][0]
    t = np.array([s for s, _ in trace]) - t0
    y = (np.array([q for _, q in trace]) - start[joint]) / np.radians(5.0)
    outside = t[np.abs(y - 1.0) > 0.02]
    assert outside.max() <= 0.5
    assert y.max() <= 1.05
    assert abs(y[-1] - 1.0) * 5.0 < 0.01


def test_stale_command_stream_brakes_to_a_controlled_stop_then_holds(states, client):
    # A state newer than the homing's last hold: a command stamped with an older one is dropped as stale.
    wait_sim_time(states, 0.05)
    start = np.array(states[-1].position)
    times = np.arange(0.0, 0.04, 0.004)
    ramp = np.tile(start, (times.size, 1))
    ramp[:, 0] += 0.4 * times
    velocity = np.zeros_like(ramp)
    velocity[:, 0] = 0.4
    servo_command(client, states, ramp, mode=JointCommand.MODE_TRACK, times=times, velocity=velocity)
    # J0 brakes at its acceleration limit once the commands are overdue: 0.4 rad/s stops in v / a.
    deceleration = MODEL.limits.acceleration[0]
    wait_sim_time(states, 0.4 / deceleration + 1.0)
    held = states[-1].position[0]
    wait_sim_time(states, 1.0)
    assert abs(np.degrees(states[-1].position[0] - held)) < 0.02  # the last of J0's slow settling
    # No further than the horizon at speed plus the braking distance, and no spring back.
    assert held <= start[0] + 0.4 * 0.04 + 0.4 ** 2 / (2 * deceleration) + np.radians(0.05)
    assert held > start[0] + 0.4 ** 2 / (2 * deceleration) - np.radians(0.05)


@pytest.mark.parametrize("bad", ["limit", "nan"])
def test_out_of_limit_and_non_finite_references_are_refused(states, client, bad):
    diagnostics = client.collect(DiagnosticArray, "/diagnostics")
    start = np.array(states[-1].position)
    target = start.copy()
    target[1] = np.radians(130.0) if bad == "limit" else float("nan")
    servo_command(client, states, target, mode=JointCommand.MODE_TRACK)
    wait_sim_time(states, 0.5)
    assert np.abs(np.degrees(np.array(states[-1].position) - start)).max() < 0.05
    # Wait for a report of this refusal: the counts are the driver's since its start (the other case
    # may have been refused already), and a report published before the refusal still names the old one.
    expected = "outside the joint limits" if bad == "limit" else "non-finite"
    wait_until(lambda: any(v.key == "last_refusal" and expected in v.value
                           for d in diagnostics for s in d.status for v in s.values), 10,
               what=f"a diagnostics report of the refusal ({expected!r})")
    refused = [int(v.value) for s in diagnostics[-1].status for v in s.values if v.key == "refused_commands"]
    assert refused and refused[0] > 0


def test_stop_holds(states, client):
    response = client.call(Trigger, "/dexter/stop")
    assert response.success and "holding" in response.message
    before = np.array(states[-1].position)
    wait_sim_time(states, 0.5)
    assert np.abs(np.degrees(np.array(states[-1].position) - before)).max() < 0.05


def test_moves_without_planner_fail_clearly_and_do_not_move(states, client):
    before = np.array(states[-1].position)
    request = MoveArmQ.Request(q=list(HOME_DEG + 5.0), velocity=0.5)
    response = client.call(MoveArmQ, "/dexter/move_arm_q", request)
    assert not response.success and "planner not running" in response.message
    response = client.call(MoveArmC, "/dexter/move_arm_c", MoveArmC.Request(p=list(MODEL.pose(MODEL.home)), elbow=90.0))
    assert not response.success and "planner not running" in response.message
    assert np.abs(np.degrees(np.array(states[-1].position) - before)).max() < 0.05


@pytest.mark.parametrize(
    "request_fields, message",
    [
        ({"q": [0, 0, 60, 0, 60, 0, 45, 130.0]}, "J7 = 130.000 deg outside [-120.0, 120.0] deg"),
        ({"q": [0, 0, 60, 0, float("nan"), 0, 45, 0]}, "q[4] is not a finite number"),
        ({"q": [0, 0, 60, 0, 60, 0, 45, 0], "velocity": 1.5}, "velocity 1.5 outside (0, 1]"),
        ({"q": [0, 0, 60, 0, 60, 0, 45, 0], "velocity": 0.0}, "velocity 0.0 outside (0, 1]"),
    ],
)
def test_bad_move_requests_are_refused_with_the_limit(states, client, request_fields, message):
    response = client.call(MoveArmQ, "/dexter/move_arm_q", MoveArmQ.Request(**request_fields))
    assert not response.success
    assert message in response.message


@pytest.mark.parametrize("param, message", [("mode:=bogus", "must be one of realtime, fast"),
                                            ("control_rate_hz:=5000.0", "5000.0")])
def test_bad_parameters_stop_the_driver_with_the_limit(ros, param, message):
    import subprocess
    import sys
    from pathlib import Path

    exe = Path(sys.executable).with_name("dexter_driver")
    result = subprocess.run([str(exe), "--ros-args", "-p", param], capture_output=True, text=True, timeout=60)
    assert result.returncode != 0
    assert message in result.stdout + result.stderr
