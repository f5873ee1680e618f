"""The cable arm's servo makes up most of the motors' Coulomb friction, so the wrist settles inside its goal.

Without the compensation the move below (the reference joint move of bench/bench_control.py, from home at
velocity 1.0) ended ABORTED: J7 stalled 0.003 deg off its goal (tolerance 0.002 deg) against the PID's dead
band ``fc / Kp``, the integral taking about a second to cross the friction after each reversal.
"""

import re

import numpy as np
import pytest

from dexter_driver.hardware.core import DriverCore
from dexter_driver.hardware.friction_compensation import MotorFrictionCompensation
from dexter_model import RobotModel
from dexter_model.coupling import Coupling
from dexter_model.motion_state import MotionState
from dexter_testing.closed_loop import make_setup, plan_joint, run_move
from dexter_testing.settle_cases import SOAK_WRIST_STALL

MODEL = RobotModel.from_yaml("dexter")
REFERENCE_MOVE_DEG = [90, 30, -40, 60, 10, 45, -30, 20]
SECTION = MODEL.config["transmission"]["friction_compensation"]


def assert_settled_inside_the_goal(setup, trace, goal):
    """SUCCEEDED, settled well before the goal time ran out, every joint inside the goal tolerance."""
    assert trace.status.state == MotionState.SUCCEEDED, trace.status.message
    assert trace.achieved_duration - trace.planned_duration < 0.5 * setup.tracker.tolerances.goal_time
    error = np.abs(trace.final_q_encoder - goal)
    assert np.all(error <= setup.tracker.tolerances.goal), np.degrees(error)


@pytest.mark.parametrize("mode", ["pd_gravity", "pid_only"])
def test_reference_move_of_the_cable_arm_settles_inside_the_goal_tolerance(mode):
    setup = make_setup(mode, model=MODEL)
    try:
        goal = MODEL.from_user(REFERENCE_MOVE_DEG)
        move = plan_joint(setup, goal, 1.0)
        assert move.success, move.reason
        assert_settled_inside_the_goal(setup, run_move(setup, move, settle_s=0.2), goal)
    finally:
        setup.close()


@pytest.fixture(scope="module")
def core():
    c = DriverCore(MODEL)
    yield c
    c.close()


def test_compensation_pushes_each_motor_towards_its_reference_and_never_beyond_the_estimate(core):
    comp = core.friction_compensation
    drive = core.drive
    C = drive.coupling.matrix()
    fc = drive.params.reflected_coulomb
    assert comp.active
    np.testing.assert_allclose(comp.coulomb, float(SECTION["motor_coulomb_fraction"]) * fc)
    assert np.all(comp.coulomb < fc)  # below the friction: it cannot move a motor by itself
    rng = np.random.default_rng(3)
    for _ in range(20):
        reference = rng.uniform(-1.0, 1.0, MODEL.n)
        phi = (C @ reference + rng.normal(0.0, 1e-4, MODEL.n)).tolist()
        motor = np.linalg.solve(C.T, comp.torque(reference.tolist(), phi))  # the torques the motors feel
        error = C @ reference - np.array(phi)
        assert np.all(np.abs(motor) <= comp.coulomb + 1e-12)
        assert np.all(motor * error >= 0.0)
        far = np.abs(error) >= comp.full_at
        np.testing.assert_allclose(np.abs(motor[far]), comp.coulomb[far])


def test_compensation_fades_out_at_the_reference(core):
    comp = core.friction_compensation
    C = core.drive.coupling.matrix()
    reference = MODEL.home
    phi = C @ reference
    np.testing.assert_allclose(comp.torque(reference.tolist(), phi.tolist()), 0.0, atol=1e-15)
    half = phi - 0.5 * comp.full_at * np.sign(np.arange(MODEL.n) % 2 - 0.5)
    motor = np.linalg.solve(C.T, comp.torque(reference.tolist(), half.tolist()))
    np.testing.assert_allclose(np.abs(motor), 0.5 * comp.coulomb, rtol=1e-9)


@pytest.mark.parametrize("section, text", [
    ({"motor_coulomb_fraction": 1.0, "full_at_counts": 2.0}, "must be in [0, 1)"),
    ({"motor_coulomb_fraction": -0.1, "full_at_counts": 2.0}, "must be in [0, 1)"),
    ({"motor_coulomb_fraction": 0.5, "full_at_counts": 0.0}, "full_at_counts must be > 0"),
    ({"motor_coulomb_fraction": 0.5}, "lacks 'full_at_counts'"),
])
def test_bad_compensation_settings_are_refused_with_the_limit(section, text):
    with pytest.raises(ValueError, match=re.escape(text)):
        MotorFrictionCompensation.from_config(section, np.full(MODEL.n, 0.05), np.full(MODEL.n, 1e-5),
                                              Coupling(MODEL.n))


def test_zero_fraction_switches_the_compensation_off():
    comp = MotorFrictionCompensation.from_config({"motor_coulomb_fraction": 0.0, "full_at_counts": 2.0},
                                                 np.full(MODEL.n, 0.05), np.full(MODEL.n, 1e-5), Coupling(MODEL.n))
    assert not comp.active


def test_a_wrist_motor_stuck_past_its_reference_is_freed_within_the_goal_time():
    # SOAK_WRIST_STALL: J7's motor sticks 7 counts past its reference after the wrist overshoots while
    # settling. Without the integral boost at standstill it stayed 0.002 deg off for the whole 2 s goal
    # time and the move ended ABORTED.
    setup = make_setup(model=MODEL)
    try:
        assert SOAK_WRIST_STALL.approach(setup).succeeded
        assert_settled_inside_the_goal(setup, SOAK_WRIST_STALL.to_goal(setup), SOAK_WRIST_STALL.goal(MODEL))
    finally:
        setup.close()
