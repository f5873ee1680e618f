"""The cable-driven Dexter's measurable behaviour on the driver core (sim time, no ROS): sag, repeatability,
coupling, ringing after a stop, elasticity compensation. The same experiments print in bench/bench_fidelity.py."""

import numpy as np
import pytest

from dexter_control.dynamics import DynamicsModel
from dexter_model import transmission_statics
from dexter_model.transmission_params import parameters_from_config
from dexter_testing import fidelity


@pytest.fixture(scope="module")
def model():
    return fidelity.default_model()


def test_payload_sag_of_the_stretched_arm_matches_the_static_model(model):
    predicted = fidelity.sag_model(model)  # J (C^T K C)^-1 J^T F
    run = fidelity.sag(model)
    assert np.linalg.norm(run["payload_sag"] - predicted) <= 0.05 * np.linalg.norm(predicted)
    # the range the configuration's transmission comment states for the payload's sag
    assert 1.5e-3 <= np.linalg.norm(run["payload_sag"]) <= 2.5e-3
    assert run["encoder_error"] <= 0.05e-3  # what the driver reports stays on the target


def test_repeatability_of_twenty_approaches(model):
    run = fidelity.repeatability(model, approaches=20)
    assert 0.2e-3 <= run["true_spread"] <= 1.0e-3
    assert run["encoder_spread"] <= 0.02e-3
    assert run["encoder_to_target"] <= 0.05e-3


def test_turning_the_j2_motor_alone_moves_j3_to_j7_as_c_says(model):
    true_change, motor_change, expected, static, band = fidelity.turn_one_motor(model, joint=2, angle_deg=5.0)
    # C^-1 e_2: J3 and J4 turn back by the same angle, J5..J7 stay (their cables cross J2 and J4 both)
    np.testing.assert_allclose(np.degrees(expected), [0, 0, 5, -5, -5, 0, 0, 0], atol=1e-12)
    others = np.delete(np.degrees(motor_change), 2)
    assert np.max(np.abs(others)) <= 0.005  # only the J2 transmission turned (encoder counts aside)
    # the links follow C^-1 less the change of their sag under gravity, within the friction band
    assert np.all(np.abs(true_change - static) <= band)
    assert np.max(np.abs(np.degrees(true_change - expected))) <= 0.15


def test_move_arm_q_of_j2_alone_leaves_the_true_j3_to_j7_within_the_compliance_deflection(model):
    change = np.degrees(fidelity.move_one_joint(model, joint=2, angle_deg=5.0))
    assert change[2] == pytest.approx(5.0, abs=0.05)
    assert np.max(np.abs(change[3:])) < 0.05


def test_the_tip_rings_at_the_predicted_locked_motor_mode_after_a_stop_and_decays(model):
    run = fidelity.stop_and_ring(model, joint=4)
    # the prediction: the lowest mode of the links on the cables with the motors held, eig(C^T K C, M(q))
    assert run["predicted"] == pytest.approx(run["modes"][0])
    assert abs(run["frequency"] / run["predicted"] - 1.0) <= 0.10
    assert run["decay"] > 0.0
    assert 10e-6 < run["amplitude"] < 1e-3


@pytest.mark.parametrize("payload", [False, True])
def test_compensation_puts_the_true_stretched_arm_on_its_goal(model, payload):
    true_error, encoder_error = fidelity.compensated_error(model, payload, compensation=True)
    assert true_error <= 0.2e-3
    assert encoder_error > 1e-3  # the encoders rest beyond the goal by the pre-deflection


def test_without_compensation_the_true_arm_sags_below_the_goal_the_encoders_reach(model):
    true_error, encoder_error = fidelity.compensated_error(model, True, compensation=False)
    assert true_error > 2e-3
    assert encoder_error <= 0.02e-3  # the controller's Cartesian goal tolerance, in encoder space


def test_static_compensation_inverts_its_own_links_estimate(model):
    params, coupling = parameters_from_config(model.config)
    dynamics = DynamicsModel(model, payload=True)
    try:
        comp = transmission_statics.StaticCompensation(params.stiffness, coupling.matrix(), dynamics.gravity)
        q = np.radians(fidelity.STRETCHED_DEG)
        reference = comp.encoder_reference(q)
        np.testing.assert_allclose(reference, transmission_statics.pre_deflected_reference(
            q, dynamics.gravity, params.stiffness, coupling.matrix()), atol=1e-15)
        assert np.max(np.abs(reference - q)) > 1e-3
        np.testing.assert_allclose(comp.links(reference), q, atol=1e-7)  # far below an encoder count (3e-6 rad)
    finally:
        dynamics.close()


def test_compensated_tracking_starts_from_the_encoder_reading_without_a_jump(model):
    from dexter_control.settings import ControllerSettings
    from dexter_control.tracking import Tracker
    from dexter_planner.planning import plan_joint_move

    assert ControllerSettings.from_config(model.config).elasticity_compensation is False  # documented default
    dynamics = DynamicsModel(model)
    try:
        tracker = Tracker.from_config(model, dynamics, elasticity_compensation=True)
        assert tracker.compensation is not None
        q_encoder = tracker.compensation.encoder_reference(model.home)  # where a compensated hold left the motors
        goal = model.home + np.radians([0, 5, 0, 0, 0, 0, 0, 0])
        plan = plan_joint_move(model, q_encoder, goal, 1.0)  # the driver plans from its encoder reading
        tracker.start(1, False, plan.times, plan.positions, plan.velocities, plan.accelerations)
        command, _ = tracker.update(0.0, q_encoder, np.zeros(model.n))
        np.testing.assert_allclose(command.position[0], q_encoder, atol=1e-9)  # no jump at the start
        # the end: the encoder reference that rests the links on the goal
        at_goal = tracker.compensation.encoder_reference(goal)
        end, status = tracker.update(plan.duration, at_goal, np.zeros(model.n))
        np.testing.assert_allclose(end.position[0], at_goal, atol=1e-9)
        assert status is None or not status.state.terminal
    finally:
        dynamics.close()
