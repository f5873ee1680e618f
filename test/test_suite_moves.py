"""End-to-end moves: driver service -> planner -> controller -> driver, all from their entry points."""

import re

import numpy as np
import pytest
from diagnostic_msgs.msg import DiagnosticArray
from geometry_msgs.msg import PoseStamped
from sensor_msgs.msg import JointState
from std_srvs.srv import Trigger

from dexter_interfaces.msg import MotionStatus
from dexter_interfaces.srv import MoveArmC, MoveArmC7
from dexter_model import RobotModel
from dexter_model.pose import pose_to_transform, rotation_error
from dexter_testing.client import drop_counts, newest_diagnostic_values, stamp_s, wait_until
from dexter_testing.suite import ended, home_arm, move_arm_q, read_c, read_q

MODEL = RobotModel.from_yaml("dexter")
HOME_DEG = MODEL.to_user(MODEL.home)


@pytest.fixture
def ready(suite, client):
    suite.wait_ready(client)
    return client


@pytest.fixture(autouse=True)
def at_home(ready):
    """Every test starts from home, whatever the one before it left behind."""
    home_arm(ready, HOME_DEG)


def pose_error(p_goal, p):
    T_goal, T = pose_to_transform(p_goal), pose_to_transform(p)
    return (1000.0 * np.linalg.norm(T_goal[:3, 3] - T[:3, 3]),
            np.degrees(np.linalg.norm(rotation_error(T_goal[:3, :3], T[:3, :3]))))


def test_move_arm_q_reaches_the_target(ready):
    target = HOME_DEG + [20.0, -10.0, -15.0, 12.0, -20.0, 15.0, -25.0, 30.0]
    response = move_arm_q(ready, target)
    assert response.success, response.message
    assert "goal reached" in response.message
    np.testing.assert_allclose(read_q(ready), target, atol=0.01)
    np.testing.assert_allclose(response.q, target, atol=0.01)


def test_move_arm_c_reaches_the_pose_on_a_straight_line(ready):
    poses = ready.collect(PoseStamped, "/dexter/ee_pose")
    p0, elbow0 = read_c(ready)
    goal = p0 + [-60.0, -80.0, 120.0, 10.0, -8.0, 5.0]
    response = ready.call(MoveArmC, "/dexter/move_arm_c",
                          MoveArmC.Request(p=goal.tolist(), elbow=elbow0 + 5.0, velocity=1.0), timeout=120)
    assert response.success, response.message
    p, elbow = read_c(ready)
    position_error, orientation_error = pose_error(goal, p)
    assert position_error <= 0.05 and orientation_error <= 0.01
    assert elbow == pytest.approx(elbow0 + 5.0, abs=0.1)
    # The measured end effector stayed on the segment from start to goal.
    a, b = p0[:3] / 1000.0, goal[:3] / 1000.0
    u = (b - a) / np.linalg.norm(b - a)
    points = np.array([[m.pose.position.x, m.pose.position.y, m.pose.position.z] for m in poses])
    offsets = points - a
    deviation = np.linalg.norm(offsets - np.outer(offsets @ u, u), axis=1)
    assert len(points) > 50 and 1000.0 * deviation.max() <= 0.5


def test_move_arm_c7_ends_with_j0_at_j0(ready):
    p0, elbow0 = read_c(ready)
    goal = p0 + [0.0, -50.0, 80.0, 0.0, 0.0, 0.0]
    j0 = HOME_DEG[0] + 12.0
    response = ready.call(MoveArmC7, "/dexter/move_arm_c7",
                          MoveArmC7.Request(p=goal.tolist(), elbow=elbow0, j0=j0, velocity=1.0), timeout=120)
    assert response.success, response.message
    assert read_q(ready)[0] == pytest.approx(j0, abs=0.01)
    p, elbow = read_c(ready)
    position_error, orientation_error = pose_error(goal, p)
    assert position_error <= 0.05 and orientation_error <= 0.01
    assert elbow == pytest.approx(elbow0, abs=0.1)


def test_move_arm_c7_keeps_j0_still_when_j0_is_current(ready):
    states = ready.collect(JointState, "/dexter/joint_states")
    q0 = read_q(ready)
    p0, elbow0 = read_c(ready)
    goal = p0 + [30.0, 0.0, 60.0, 0.0, 0.0, 0.0]
    response = ready.call(MoveArmC7, "/dexter/move_arm_c7",
                          MoveArmC7.Request(p=goal.tolist(), elbow=elbow0, j0=float(q0[0]), velocity=1.0),
                          timeout=120)
    assert response.success, response.message
    j0_trace = np.degrees([m.position[0] for m in states])
    assert len(j0_trace) > 50
    # J0's planned path is constant (checked bit for bit in test_planner.py); under PD + gravity the
    # measured J0 only deflects by the dynamic coupling of the other joints, and returns.
    assert np.abs(j0_trace - q0[0]).max() <= 0.05
    assert read_q(ready)[0] == pytest.approx(q0[0], abs=0.002)


def test_wait_false_returns_at_once_and_status_reports_progress(ready):
    statuses = ready.collect(MotionStatus, "/dexter/motion_status", matched=True)
    target = HOME_DEG + [15.0, 0, 0, 0, 0, 0, 0, 0]
    response = move_arm_q(ready, target, wait=False)
    statuses_at_answer = list(statuses)
    assert response.success and "accepted" in response.message
    motion_id = int(re.match(r"motion (\d+) accepted", response.message).group(1))
    # It answered before the motion was over: no terminal status had arrived, the arm had hardly moved.
    assert not [s for s in statuses_at_answer if s.motion_id == motion_id and s.state >= MotionStatus.SUCCEEDED]
    assert abs(response.q[0] - HOME_DEG[0]) < 0.5 * 15.0, response.q
    wait_until(lambda: any(s.motion_id == motion_id and s.state == MotionStatus.SUCCEEDED for s in statuses), 60,
               what="completion")
    mine = [s for s in statuses if s.motion_id == motion_id]
    progress = [s.progress for s in mine if s.state == MotionStatus.EXECUTING]
    assert len(progress) >= 3 and progress == sorted(progress)
    assert mine[-1].state == MotionStatus.SUCCEEDED and mine[-1].progress == 1.0


def test_a_second_move_while_one_runs_is_refused_busy(ready):
    first = move_arm_q(ready, HOME_DEG + [40.0, 0, 0, 0, 0, 0, 0, 0], wait=False)
    assert first.success
    second = move_arm_q(ready, HOME_DEG + [-40.0, 0, 0, 0, 0, 0, 0, 0])
    assert not second.success and "busy" in second.message
    ready.call(Trigger, "/dexter/stop")


def test_stop_mid_move_holds(ready):
    statuses = ready.collect(MotionStatus, "/dexter/motion_status", matched=True)
    diagnostics = ready.collect(DiagnosticArray, "/diagnostics", matched=True)
    states = ready.collect(JointState, "/dexter/joint_states")
    wait_until(lambda: newest_diagnostic_values(diagnostics), 30, what="the driver's diagnostics")
    before = drop_counts(newest_diagnostic_values(diagnostics))
    assert move_arm_q(ready, HOME_DEG + [60.0, 0, 0, 0, 0, 0, 0, 0], velocity=0.5, wait=False).success
    wait_until(lambda: any(s.state == MotionStatus.EXECUTING and s.progress > 0.2 for s in statuses), 60,
               what="progress")
    response = ready.call(Trigger, "/dexter/stop")
    assert response.success and "stopped" in response.message
    # The STOPPED status carries the sim time of the stop; the newest state this client has taken can lag it.
    stopped_at = stamp_s(ended(statuses, MotionStatus.STOPPED))
    assert stopped_at > stamp_s(states[0])
    wait_until(lambda: stamp_s(states[-1]) > stopped_at + 2.0, 60, what="2 s of sim time")
    late = np.array([m.position[0] for m in states if stamp_s(m) > stopped_at + 1.0])
    assert np.degrees(np.ptp(late)) < 0.01  # at rest and holding
    assert np.degrees(late[-1]) < HOME_DEG[0] + 60.0 - 1.0  # stopped short of the goal
    # The driver closes the motion when it stops the arm; the controller's last command and its STOPPED
    # status come after that. They are counted as the ended motion's, not as traffic of another motion.
    seen = len(diagnostics)
    wait_until(lambda: newest_diagnostic_values(diagnostics, start=seen), 30, what="newer driver diagnostics")
    after = drop_counts(newest_diagnostic_values(diagnostics))
    drops = {k: count - before.get(k, 0) for k, count in after.items() if count != before.get(k, 0)}
    assert drops.get("dropped motion_status old_motion", 0) >= 1, drops
    assert not [k for k in drops if k.endswith("not_the_running_motion")], drops


def test_unreachable_and_out_of_limit_targets_are_refused_without_motion(ready):
    before = read_q(ready)
    response = ready.call(MoveArmC, "/dexter/move_arm_c",
                          MoveArmC.Request(p=[2000.0, 0.0, 0.0, 0.0, 90.0, 0.0], elbow=0.0, velocity=0.5))
    assert not response.success and "unreachable" in response.message
    response = move_arm_q(ready, HOME_DEG + [0, 0, 0, 0, 0, 0, 0, 130.0])
    assert not response.success and "outside" in response.message and "120.0" in response.message
    response = ready.call(MoveArmC7, "/dexter/move_arm_c7",
                          MoveArmC7.Request(p=list(MODEL.pose(MODEL.home)), elbow=90.0, j0=200.0, velocity=0.5))
    assert not response.success and "J0 limits [-175.0, 175.0]" in response.message
    np.testing.assert_allclose(read_q(ready), before, atol=0.005)
