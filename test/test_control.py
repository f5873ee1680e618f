"""Controller laws and tracking without ROS, closed over the simulated driver core."""

import math

import numpy as np
import pytest

from dexter_control.dynamics import DynamicsModel
from dexter_control.laws import OperationalSpaceCorrection, feedforward, task_error
from dexter_control.tracking import Tolerances, Tracker
from dexter_model.motion_state import ErrorCode, MotionState
from dexter_driver.hardware.core import DriverCore
from dexter_model import RobotModel
from dexter_planner.ik import IKSolver
from dexter_planner.planning import plan_cartesian_move, plan_joint_move

MODEL = RobotModel.from_yaml("dexter")
CONTROLLER = MODEL.config["controller"]


@pytest.fixture(scope="module")
def dynamics():
    d = DynamicsModel(MODEL)
    yield d
    d.close()


def tracker(dynamics, mode="pd_gravity", **overrides):
    tol = Tolerances.from_config(CONTROLLER, MODEL.joint_names)
    for key, value in overrides.items():
        tol = Tolerances(**{**tol.__dict__, key: value})
    return Tracker(MODEL, dynamics, mode, 0.004, 10, tol, CONTROLLER["cartesian_gain_1_s"],
                   cartesian_position_gain=CONTROLLER["cartesian_position_gain"])


def run(core, tr, max_steps=20000, on_tick=None):
    """The fast-mode loop: a command per 4th step, applied from the next step. Returns the final status."""
    for _ in range(max_steps):
        if core.steps % 4 == 0:
            m = core.measurement()
            command, status = tr.update(m.time, m.position, m.velocity)
            if on_tick is not None:
                on_tick(core)
            if command is not None:
                if command.hold:
                    core.hold(command.hold_position)
                else:
                    assert core.command(m.time, command.sample_times, command.position.ravel(),
                                        command.velocity.ravel(), command.effort.ravel()) == ""
            if status is not None and status.state.terminal:
                return status
        core.step()
    raise AssertionError("the motion did not end")


def test_computed_torque_at_rest_is_gravity(dynamics):
    q = MODEL.home[None, :]
    zeros = np.zeros_like(q)
    np.testing.assert_allclose(feedforward("computed_torque", dynamics, q, zeros, zeros),
                               feedforward("pd_gravity", dynamics, q, zeros, zeros), atol=1e-9)
    np.testing.assert_array_equal(feedforward("pid_only", dynamics, q, zeros, zeros), 0.0)
    with pytest.raises(ValueError, match="unknown control mode"):
        feedforward("bogus", dynamics, q, zeros, zeros)


def test_correction_vanishes_on_the_path_and_opposes_an_error():
    correction = OperationalSpaceCorrection(MODEL, gain=20.0, position_gain=2.0)
    free = np.arange(8)
    offset, rate = correction.correct(MODEL.home, MODEL.home, free)
    np.testing.assert_array_equal(offset, 0.0)
    lagging = MODEL.home.copy()
    lagging[2] -= 1e-3
    offset, rate = correction.correct(MODEL.home, lagging, free)
    # The correction moves the measured pose toward the desired one.
    e_before = np.linalg.norm(task_error(MODEL, MODEL.home, lagging)[:3])
    e_after = np.linalg.norm(task_error(MODEL, MODEL.home, lagging + offset / 2.0)[:3])
    assert e_after < e_before
    assert rate @ offset > 0


@pytest.mark.parametrize("mode", ["pd_gravity", "computed_torque", "pid_only"])
def test_joint_move_succeeds_within_goal_tolerance(dynamics, mode):
    core = DriverCore(MODEL)
    try:
        goal = MODEL.home + np.radians([10.0, -5.0, 8.0, 0.0, 6.0, 0.0, -7.0, 4.0])
        plan = plan_joint_move(MODEL, core.measurement().position, goal, 1.0)
        tr = tracker(dynamics, mode)
        _, accepted = tr.start(1, False, plan.times, plan.positions, plan.velocities, plan.accelerations)
        assert accepted.state == MotionState.ACCEPTED
        status = run(core, tr)
        assert status.state == MotionState.SUCCEEDED, status.message
        for _ in range(500):
            core.step()
        error = np.degrees(np.abs(core.sim.state()[0] - goal))
        assert error.max() <= 0.01
    finally:
        core.close()


def test_cartesian_move_stays_on_the_line(dynamics):
    core = DriverCore(MODEL)
    try:
        ik = IKSolver(MODEL)
        q0 = core.measurement().position
        T0 = MODEL.fk(q0)
        T1 = T0.copy()
        T1[:3, 3] += [0.15, 0.0, 0.0]
        plan = plan_cartesian_move(MODEL, ik, q0, T1, MODEL.elbow_angle(q0), 1.0)
        tr = tracker(dynamics)
        tr.start(2, True, plan.times, plan.positions, plan.velocities, plan.accelerations)
        a, b = T0[:3, 3], T1[:3, 3]
        u = (b - a) / np.linalg.norm(b - a)
        worst = []

        def deviation(c):
            d = MODEL.fk(c.sim.state()[0])[:3, 3] - a
            worst.append(np.linalg.norm(d - (d @ u) * u))

        status = run(core, tr, on_tick=deviation)
        assert status.state == MotionState.SUCCEEDED, status.message
        assert 1000.0 * max(worst) <= 0.5
        for _ in range(500):
            core.step()
        assert 1000.0 * np.linalg.norm(MODEL.fk(core.sim.state()[0])[:3, 3] - b) <= 0.05
    finally:
        core.close()


def test_path_tolerance_violation_aborts_and_holds(dynamics):
    core = DriverCore(MODEL)
    try:
        goal = MODEL.home + np.radians([20.0, 0, 0, 0, 0, 0, 0, 0])
        plan = plan_joint_move(MODEL, core.measurement().position, goal, 1.0)
        tr = tracker(dynamics, path=np.full(8, np.radians(0.001)))
        tr.start(3, False, plan.times, plan.positions, plan.velocities, plan.accelerations)
        status = run(core, tr)
        assert status.state == MotionState.ABORTED and status.error_code == ErrorCode.PATH_TOLERANCE_VIOLATED
        assert not tr.active
    finally:
        core.close()


def test_success_needs_the_goal_held_for_the_settle_time(dynamics):
    tr = tracker(dynamics)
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


def test_stop_ends_the_motion(dynamics):
    tr = tracker(dynamics)
    plan = plan_joint_move(MODEL, MODEL.home, MODEL.home + 0.1, 1.0)
    tr.start(5, False, plan.times, plan.positions, plan.velocities, plan.accelerations)
    assert tr.stop(6) is None  # another motion: ignored
    assert tr.stop(5).state == MotionState.STOPPED and not tr.active


def test_goal_tolerances_come_from_the_config():
    tol = Tolerances.from_config(CONTROLLER, MODEL.joint_names)
    assert tol.goal[0] == pytest.approx(math.radians(0.002))
    assert tol.position == pytest.approx(0.02e-3)
