"""Controller laws and tracking without ROS, closed over the simulated driver core (dexter_testing.closed_loop)."""

import copy
import dataclasses
import math
import re

import numpy as np
import pytest

from dexter_control.dynamics import DynamicsModel
from scipy.spatial.transform import Rotation

from dexter_control.laws import MODES, OperationalSpaceCorrection, TaskKinematics, feedforward, rotation_vector
from dexter_control.tracking import Tolerances, Tracker
from dexter_model.motion_state import ErrorCode, MotionState
from dexter_model import RobotModel
from dexter_model.pose import rotation_error, wrap_angle
from dexter_planner.ik import IKSolver
from dexter_planner.planning import plan_joint_move
from dexter_testing.closed_loop import make_setup, plan_cartesian, plan_joint, run_move

MODEL = RobotModel.from_yaml("dexter")
CONTROLLER = MODEL.config["controller"]


@pytest.fixture(scope="module")
def dynamics():
    d = DynamicsModel(MODEL)
    yield d
    d.close()


@pytest.fixture
def closed_loop(request):
    """A fresh arm at home with its tracker (``request.param``: keywords of ``make_setup``)."""
    setup = make_setup(model=MODEL, **getattr(request, "param", {}))
    yield setup
    setup.close()


def test_computed_torque_at_rest_is_gravity(dynamics):
    q = MODEL.home[None, :]
    zeros = np.zeros_like(q)
    np.testing.assert_allclose(feedforward("computed_torque", dynamics, q, zeros, zeros),
                               feedforward("pd_gravity", dynamics, q, zeros, zeros), atol=1e-9)
    np.testing.assert_array_equal(feedforward("pid_only", dynamics, q, zeros, zeros), 0.0)
    with pytest.raises(ValueError, match="unknown control mode"):
        feedforward("bogus", dynamics, q, zeros, zeros)


def test_correction_vanishes_on_the_path_and_opposes_an_error():
    task = TaskKinematics(MODEL)
    correction = OperationalSpaceCorrection(task, gain=20.0, position_gain=2.0)
    free = np.arange(8)
    offset, rate = correction.correct(MODEL.home, MODEL.home, free)
    np.testing.assert_array_equal(offset, 0.0)
    lagging = MODEL.home.copy()
    lagging[2] -= 1e-3
    offset, rate = correction.correct(MODEL.home, lagging, free)
    # The correction moves the measured pose toward the desired one.
    e_before = np.linalg.norm(task.error(MODEL.home, lagging)[:3])
    e_after = np.linalg.norm(task.error(MODEL.home, lagging + offset / 2.0)[:3])
    assert e_after < e_before
    assert rate @ offset > 0


@pytest.mark.parametrize("angle_deg", [0.01, 5.0, 90.0, 179.0])
def test_task_kinematics_match_the_robot_model(angle_deg):
    """The fused-kernel task error and Jacobian are the model's fk, rotation_error, jacobian and elbow."""
    rng = np.random.default_rng(int(angle_deg * 100))
    q_measured = MODEL.home + rng.uniform(-0.5, 0.5, MODEL.n)
    T = MODEL.fk(q_measured)
    axis = rng.normal(size=3)
    R_goal = Rotation.from_rotvec(math.radians(angle_deg) * axis / np.linalg.norm(axis)).as_matrix() @ T[:3, :3]
    q_desired = q_measured + rng.uniform(-0.3, 0.3, MODEL.n)
    T_d = MODEL.fk(q_desired)
    expected = np.concatenate([T_d[:3, 3] - T[:3, 3], rotation_error(T_d[:3, :3], T[:3, :3]),
                               [wrap_angle(MODEL.elbow_angle(q_desired) - MODEL.elbow_angle(q_measured))]])
    error, J = TaskKinematics(MODEL).error_and_jacobian(q_desired, q_measured)
    np.testing.assert_allclose(error, expected, rtol=0.0, atol=1e-12)
    np.testing.assert_allclose(TaskKinematics(MODEL).error(q_desired, q_measured), expected, rtol=0.0, atol=1e-12)
    np.testing.assert_allclose(J, np.vstack([MODEL.jacobian(q_measured), MODEL.elbow(q_measured)[1]]),
                               rtol=0.0, atol=1e-12)
    np.testing.assert_allclose(rotation_vector(R_goal @ T[:3, :3].T),
                               rotation_error(R_goal, T[:3, :3]), rtol=0.0, atol=1e-12)


@pytest.mark.parametrize("closed_loop", [{"mode": mode} for mode in MODES], indirect=True, ids=MODES)
def test_joint_move_succeeds_within_goal_tolerance(closed_loop):
    goal = MODEL.home + np.radians([10.0, -5.0, 8.0, 0.0, 6.0, 0.0, -7.0, 4.0])
    trace = run_move(closed_loop, plan_joint(closed_loop, goal, 1.0), settle_s=0.5)
    assert trace.succeeded, trace.status.message
    assert np.degrees(np.abs(trace.final_q_encoder - goal)).max() <= 0.01


def test_cartesian_move_stays_on_the_line(closed_loop):
    q0 = closed_loop.core.measurement().position
    T0 = MODEL.fk(q0)
    T1 = T0.copy()
    T1[:3, 3] += [0.15, 0.0, 0.0]
    move = plan_cartesian(closed_loop, IKSolver(MODEL), T1, MODEL.elbow_angle(q0), 1.0)
    assert move.success, move.reason
    trace = run_move(closed_loop, move, settle_s=0.5)
    assert trace.succeeded, trace.status.message
    a, b = T0[:3, 3], T1[:3, 3]
    u = (b - a) / np.linalg.norm(b - a)
    offsets = np.array([MODEL.fk(q)[:3, 3] for q in trace.q_encoder]) - a
    deviation = np.linalg.norm(offsets - np.outer(offsets @ u, u), axis=1)
    assert 1000.0 * deviation.max() <= 0.5
    assert 1000.0 * np.linalg.norm(MODEL.fk(trace.final_q_encoder)[:3, 3] - b) <= 0.05


TIGHT_PATH = dataclasses.replace(Tolerances.from_config(CONTROLLER, MODEL.joint_names),
                                 path=np.full(8, np.radians(0.001)))


@pytest.mark.parametrize("closed_loop", [{"tolerances": TIGHT_PATH}], indirect=True)
def test_path_tolerance_violation_aborts_and_holds(closed_loop):
    goal = MODEL.home + np.radians([20.0, 0, 0, 0, 0, 0, 0, 0])
    trace = run_move(closed_loop, plan_joint(closed_loop, goal, 1.0), settle_s=0.5)
    assert trace.status.state == MotionState.ABORTED and trace.status.error_code == ErrorCode.PATH_TOLERANCE_VIOLATED
    assert "path tolerance" in trace.status.message
    assert not closed_loop.tracker.active
    # Held where it was when the motion was aborted, far from the goal; at rest by the end of the hold.
    assert np.degrees(abs(trace.final_q_encoder[0] - goal[0])) > 15.0
    assert np.degrees(np.ptp(trace.settle_q_encoder[-100:], axis=0)).max() < 0.001


def test_success_needs_the_goal_held_for_the_settle_time(dynamics):
    tr = Tracker.from_config(MODEL, dynamics)
    q = MODEL.home.copy()
    times = np.array([0.0, 0.01])
    tr.start(4, False, times, np.vstack([q, q]), np.zeros((2, 8)), np.zeros((2, 8)))
    t = 0.0
    states = []
    while tr.active:
        _, status = tr.update(t, q, np.zeros(8))
        if status is not None:
            states.append((t, status.state))
        t += 0.004
    success_time = [s for s in states if s[1] == MotionState.SUCCEEDED][0][0]
    assert success_time >= 0.01 + CONTROLLER["settle_time_s"] - 1e-9


def test_a_goal_reached_too_late_to_be_held_aborts_and_says_how_long_it_held(dynamics):
    tr = Tracker.from_config(MODEL, dynamics)
    q = MODEL.home.copy()
    tr.start(4, False, np.array([0.0, 0.01]), np.vstack([q, q]), np.zeros((2, 8)), np.zeros((2, 8)))
    off = q + 2.0 * tr.tolerances.goal
    late = 0.01 + tr.tolerances.goal_time
    inside_from = late - 0.5 * tr.tolerances.settle_time  # reaches the goal half a settle time too late
    t, status = 0.0, None
    while tr.active:
        _, status = tr.update(t, q if t >= inside_from else off, np.zeros(8))
        t += 0.004
    assert status.state == MotionState.ABORTED and status.error_code == ErrorCode.GOAL_TOLERANCE_VIOLATED
    assert "goal not reached" in status.message and "inside the tolerance only for the last" in status.message
    held = float(re.search(r"last ([0-9.]+) s of the ([0-9.]+) s it must hold", status.message).group(1))
    assert held == pytest.approx(0.5 * tr.tolerances.settle_time, abs=0.005)


def test_stop_ends_the_motion(dynamics):
    tr = Tracker.from_config(MODEL, dynamics)
    plan = plan_joint_move(MODEL, MODEL.home, MODEL.home + 0.1, 1.0)
    preempted, accepted = tr.start(5, False, plan.times, plan.positions, plan.velocities, plan.accelerations)
    assert preempted is None and accepted.state == MotionState.ACCEPTED and tr.active
    assert tr.stop(6) is None  # another motion: ignored
    assert tr.stop(5).state == MotionState.STOPPED and not tr.active


def test_goal_tolerances_come_from_the_config():
    tol = Tolerances.from_config(CONTROLLER, MODEL.joint_names)
    assert tol.goal[0] == pytest.approx(math.radians(0.002))
    assert tol.position == pytest.approx(0.02e-3)


def test_tracker_from_config_reads_the_controller_section(dynamics):
    tr = Tracker.from_config(MODEL, dynamics)
    assert tr.mode == CONTROLLER["mode"]
    assert tr.period == pytest.approx(1.0 / CONTROLLER["rate_hz"])
    np.testing.assert_allclose(tr.offsets, tr.period * np.arange(CONTROLLER["horizon_samples"]))
    assert tr.status_period == CONTROLLER["status_period_s"]
    assert tr.correction.gain == CONTROLLER["cartesian_gain_1_s"]
    assert tr.correction.position_gain == CONTROLLER["cartesian_position_gain"]
    expected = Tolerances.from_config(CONTROLLER, MODEL.joint_names)
    for field in dataclasses.fields(Tolerances):
        np.testing.assert_array_equal(getattr(tr.tolerances, field.name), getattr(expected, field.name))


def test_tracker_from_config_takes_the_node_parameters_and_another_config(dynamics):
    tr = Tracker.from_config(MODEL, dynamics, mode="pid_only", rate_hz=100.0, horizon_samples=4, cartesian_gain=0.0,
                             cartesian_position_gain=0.0, status_period=0.5, tolerances=TIGHT_PATH)
    assert tr.mode == "pid_only" and tr.period == pytest.approx(0.01) and tr.offsets.size == 4
    assert tr.correction is None and tr.status_period == 0.5 and tr.tolerances is TIGHT_PATH
    config = copy.deepcopy(MODEL.config)
    config["controller"]["rate_hz"] = 500.0
    config["controller"]["settle_time_s"] = 0.25
    other = Tracker.from_config(MODEL, dynamics, config)
    assert other.period == pytest.approx(0.002) and other.tolerances.settle_time == 0.25
