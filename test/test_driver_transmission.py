"""The servo core's transmission choice: rigid is today's arm bit for bit, cable reports its encoders apart
from the true link state, decouples them through C^-1 and holds gravity through the cables."""

import json

import numpy as np
import pytest
from rigid_sequence import REFERENCE, digest_at_commit, rigid_core, run_sequence

from dexter_driver.hardware.core import DriverCore, Transmission
from dexter_model import RobotModel
from dexter_model import transmission_statics


@pytest.fixture(scope="module")
def model():
    return RobotModel.from_yaml("dexter")


def test_rigid_measures_bit_for_bit_what_the_core_measured_before_the_cable_model():
    recorded = json.loads(REFERENCE.read_text())
    digest, steps = run_sequence(rigid_core)
    assert steps == recorded["steps"]
    if digest in recorded["sha256"]:
        return
    # A kind of machine not recorded yet: the code from before the cable model runs here too.
    old = digest_at_commit(recorded["commit"])
    assert old is not None, (f"digest {digest} is not among those recorded, and this clone's history lacks commit "
                             f"{recorded['commit']} to rerun the old core on this machine")
    assert (digest, steps) == old


def test_a_bad_transmission_is_refused_by_name(model):
    with pytest.raises(ValueError, match="transmission must be one of"):
        DriverCore(model, transmission="belt")


def test_the_default_is_the_cable_arm(model):
    core = DriverCore(model)
    try:
        assert core.transmission is Transmission.CABLE and core.drive is not None
    finally:
        core.close()


def test_cable_encoders_read_the_motors_decoupled_and_the_truth_is_apart(model):
    core = DriverCore(model)
    try:
        for _ in range(200):
            m = core.step()
        C = core.drive.coupling.matrix()
        phi = np.asarray(core.drive.phi)
        # what the driver reports is C^-1 of the quantised motor angles over their reductions
        reported = core.step().position
        resolution = np.asarray(model.config["encoders"]["resolution_counts_per_turn"], dtype=float)
        reduction = np.asarray(model.config["encoders"]["reduction_ratio"], dtype=float)
        counts = np.rint(phi * resolution * reduction / (2 * np.pi))
        np.testing.assert_allclose(reported, np.linalg.solve(C, counts * 2 * np.pi / (resolution * reduction)),
                                   atol=1e-12)
        # the true links sag below the encoder reading by the compliance under gravity
        m = core.measurement()
        sag = np.asarray(m.position) - m.true_position
        expected = transmission_statics.joint_deflection(core.sim.gravity_torque(m.true_position),
                                                         core.drive.params.stiffness, C)
        np.testing.assert_allclose(sag, expected, atol=2e-4)  # rad: encoder counts and the friction band
        assert np.max(np.abs(sag)) > 1e-4
        np.testing.assert_allclose(m.true_velocity, 0.0, atol=1e-3)
    finally:
        core.close()


def test_rigid_truth_is_the_simulated_link_state(model):
    core = DriverCore(model, transmission="rigid")
    try:
        for _ in range(10):
            m = core.step()
        q, qd = core.sim.state()  # after the step, so compare with the next measurement's truth
        m = core.step()
        np.testing.assert_array_equal(m.true_position, q)
        np.testing.assert_array_equal(m.true_velocity, qd)
        assert np.max(np.abs(m.position - q)) <= np.max(2 * np.pi / (
            np.asarray(model.config["encoders"]["resolution_counts_per_turn"], dtype=float)
            * np.asarray(model.config["encoders"]["reduction_ratio"], dtype=float)))
    finally:
        core.close()


@pytest.mark.parametrize("payload", [False, True])
def test_cable_arm_starts_at_rest_and_holds_its_encoders_on_home(model, payload):
    core = DriverCore(model, payload=payload)
    try:
        home = core.measurement().position.copy()
        worst = 0.0
        for _ in range(2000):
            m = core.step()
            worst = max(worst, float(np.max(np.abs(m.position - home))))
        assert np.degrees(worst) < 0.005
        assert np.max(np.abs(m.true_velocity)) < 1e-3
    finally:
        core.close()
