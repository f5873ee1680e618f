"""Statics of the cable transmissions and checks of their configuration."""

import copy

import numpy as np
import pytest
from transmission_helpers import H, RigidLinks, without_link_friction

from dexter_model import transmission_statics as compliance
from dexter_driver.hardware.transmission import (
    MAX_STEP_OMEGA, TransmissionConfigError, TransmissionModel, parameters_from_config)
from dexter_model import RobotModel


@pytest.fixture(scope="module")
def config():
    return RobotModel.from_yaml("dexter").config


# --- statics -------------------------------------------------------------------------------


def test_compliance_is_the_inverse_of_the_coupled_stiffness(config):
    params, coupling = parameters_from_config(config)
    C, K = coupling.matrix(), params.stiffness
    np.testing.assert_allclose(compliance.joint_compliance(K, C) @ (C.T @ np.diag(K) @ C), np.eye(8), atol=1e-12)
    # a torque on J2 alone loads only J2's cable; the distal joints follow it back through C^-1
    dq = compliance.joint_deflection(np.eye(8)[2] * 10.0, K, C)
    np.testing.assert_allclose(dq, 10.0 / K[2] * np.linalg.solve(C, np.eye(8)[2]), atol=1e-15)


def test_static_deflection_by_hand_for_two_coupled_joints():
    # planar two-link arm, l1 = l2 = 1 m, stretched along x; cable 2 crosses joint 1
    J = np.array([[0.0, 0.0], [2.0, 1.0]])  # tip velocity (x, y) per joint rate
    C = np.array([[1.0, 0.0], [1.0, 1.0]])
    K = np.array([1000.0, 200.0])
    F = np.array([0.0, -10.0])
    # tau = J^T F = (-20, -10); cables C^-T tau = (-10, -10); stretch (-0.01, -0.05); dq = C^-1 stretch
    dq = np.array([-0.01, -0.04])
    np.testing.assert_allclose(compliance.joint_deflection(J.T @ F, K, C), dq, atol=1e-15)
    np.testing.assert_allclose(compliance.static_deflection(J, F, K, C), J @ dq, atol=1e-15)


def test_links_settle_at_the_static_deflection_under_an_external_torque(config):
    # motors held by their stiction: the cables alone carry the load
    model = TransmissionModel.from_config(without_link_friction(config, motor_coulomb=100.0), H)
    links = RigidLinks([6.0, 1.5, 0.8, 0.05, 0.14, 0.01, 0.01, 0.01])
    model.reset(links.q)
    external = np.array([5.0, -3.0, 2.0, 0.5, -1.0, 0.2, 0.1, -0.05])
    for _ in range(10000):
        links.step(model.step([0.0] * 8, links.q.tolist(), links.qd.tolist()), external)
    expected = compliance.joint_deflection(external, model.params.stiffness, model.coupling.matrix())
    np.testing.assert_allclose(links.q, expected, rtol=1e-6, atol=1e-9)


def test_a_pre_deflected_reference_rests_the_links_on_the_goal():
    C = np.array([[1.0, 0.0], [1.0, 1.0]])
    K = np.array([1000.0, 200.0])
    load = lambda q: np.array([20.0 * np.cos(q[0]), 5.0 * np.cos(q[0] + q[1])])  # noqa: E731
    goal = np.array([0.3, -0.5])
    reference = compliance.pre_deflected_reference(goal, load, K, C)
    assert np.all(np.abs(reference - goal) > 1e-3)
    rest = compliance.equilibrium(reference, load, K, C, tolerance=1e-13)
    assert rest.success, rest.reason
    np.testing.assert_allclose(rest.q, goal, atol=1e-12)


def test_point_mass_wrench():
    wrench = compliance.point_mass_wrench(2.0, [1.0, 0.0, 0.5], [0.0, 0.0, 0.5], gravity=10.0)
    np.testing.assert_allclose(wrench, [0, 0, -20, 0, 20, 0])


def test_equilibrium_solves_a_load_that_changes_with_the_pose():
    C = np.array([[1.0, 0.0], [1.0, 1.0]])
    K = np.array([1000.0, 200.0])
    G = np.array([[-50.0, 0.0], [0.0, -10.0]])
    load = lambda q: np.array([20.0, 5.0]) + G @ q  # noqa: E731
    q_enc = np.array([0.1, -0.2])
    rest = compliance.equilibrium(q_enc, load, K, C)
    stiff = C.T @ np.diag(K) @ C
    assert rest.success, rest.reason
    np.testing.assert_allclose(stiff @ (q_enc - rest.q), load(rest.q), atol=1e-6)
    np.testing.assert_allclose(rest.q, np.linalg.solve(stiff + G, stiff @ q_enc - [20.0, 5.0]), atol=1e-9)
    runaway = compliance.equilibrium(q_enc, lambda q: 5000.0 * q, K, C, max_iterations=30)
    assert not runaway.success and "iterations" in runaway.reason


def test_the_configured_arm_keeps_every_mode_inside_the_step_limit(config):
    from dexter_driver.hardware.sim import ArmSimulation
    import pybullet

    model = RobotModel(config)
    params, coupling = parameters_from_config(config)
    C = coupling.matrix()
    rng = np.random.default_rng(1)
    poses = [np.radians([0, 90, 0, 0, 0, 0, 0, 0]), np.zeros(8), model.home]
    poses += list(rng.uniform(model.limits.lower, model.limits.upper, (60, 8)))
    worst = 0.0
    for payload in (False, True):
        sim = ArmSimulation(model, H, payload=payload)
        try:
            for q in poses:
                M = np.array(pybullet.calculateMassMatrix(sim.body, q.tolist(), physicsClientId=sim.client))
                w = compliance.modal_frequencies(M, params.stiffness, C, params.reflected_inertia)
                worst = max(worst, float(w[-1]))
        finally:
            sim.close()
    assert H * worst < MAX_STEP_OMEGA
    assert H * worst == pytest.approx(1.12, abs=0.05)  # the figure the configuration states


def test_the_static_payload_sag_lies_in_the_range_the_configuration_states(config):
    model = RobotModel(config)
    params, coupling = parameters_from_config(config)
    q = np.radians([0, 90, 0, 0, 0, 0, 0, 0])
    T = model.fk(q)
    com = T[:3, 3] + T[:3, :3] @ (np.asarray(config["payload"]["com_mm"]) / 1000.0)
    wrench = compliance.point_mass_wrench(config["payload"]["mass_kg"], com, T[:3, 3])
    sag = compliance.static_deflection(model.jacobian(q), wrench, params.stiffness, coupling.matrix())[:3]
    assert 1.5e-3 <= np.linalg.norm(sag) <= 2.5e-3
    assert sag[2] < 0  # downwards


# --- configuration --------------------------------------------------------------------------


def broken(config, path, value):
    """A copy of ``config`` with the item at ``path`` (keys) set to ``value`` (None deletes it)."""
    config = copy.deepcopy(config)
    node = config
    for key in path[:-1]:
        node = node[key]
    if value is None:
        del node[path[-1]]
    else:
        node[path[-1]] = value
    return config


@pytest.mark.parametrize("path, value, message", [
    (("transmission",), None, "lacks the 'transmission' section"),
    (("transmission", "joints", "J4"), None, "transmission.joints.J4 is missing"),
    (("transmission", "joints", "J4", "stiffness_nm_per_rad"), None,
     r"transmission.joints.J4.stiffness_nm_per_rad is missing \(N m/rad\)"),
    (("transmission", "joints", "J4", "stiffness_nm_per_rad"), -5.0,
     r"transmission.joints.J4.stiffness_nm_per_rad must be > 0 N m/rad, got -5.0"),
    (("transmission", "joints", "J3", "damping_nm_s_per_rad"), -0.1,
     r"transmission.joints.J3.damping_nm_s_per_rad must be >= 0 N m s/rad, got -0.1"),
    (("transmission", "joints", "J5", "motor_inertia_kgm2"), 0.0,
     r"transmission.joints.J5.motor_inertia_kgm2 must be > 0 kg m\^2, got 0.0"),
    (("transmission", "joints", "J6", "link_coulomb_nm"), float("nan"),
     r"transmission.joints.J6.link_coulomb_nm must be a finite number in N m, got nan"),
    (("transmission", "joints", "J7", "motor_coulomb_nm"), "low",
     r"transmission.joints.J7.motor_coulomb_nm must be a finite number in N m, got 'low'"),
    (("transmission", "joints", "J2", "drive"), "belt",
     r"transmission.joints.J2.drive must be one of \['gear', 'cable'\], got 'belt'"),
    (("transmission", "joints", "J9"), {}, r"unknown joints \['J9'\]"),
    (("transmission", "routing", "J1"), {"J0": 1}, "J1 is not cable-driven, it has no cable to route"),
    (("transmission", "routing", "J3"), {"J1": 1}, r"transmission.routing.J3.J1: J1 is not cable-driven"),
    (("transmission", "routing", "J3"), {"J4": 1}, "a cable crosses only proximal joints, J4 is not before J3"),
    (("transmission", "routing", "J3"), {"J2": 2}, r"must be \+1 \(open loop over the idler\) or -1"),
    (("transmission", "routing", "J3"), {"J2": True}, r"must be \+1 .* got True"),
    (("transmission", "routing", "J3"), {"Jx": 1}, "unknown joint 'Jx'"),
    (("encoders", "reduction_ratio"), [100.0] * 7, r"encoders.reduction_ratio needs 8 values > 0"),
])
def test_configuration_errors_name_the_key_and_the_limit(config, path, value, message):
    with pytest.raises(TransmissionConfigError, match=message):
        TransmissionModel.from_config(broken(config, path, value), H)


def test_a_period_too_long_for_the_stiffest_transmission_is_refused(config):
    expected = (r"transmission.joints.J\d.stiffness_nm_per_rad = .*needs a control period <= .* ms "
                r"\(h w <= 1.5\), the period is 10.000 ms")
    with pytest.raises(TransmissionConfigError, match=expected):
        TransmissionModel.from_config(config, 0.01)
    # the smallest link inertia seen by J1's transmission (arm stretched along its axis) is checked when given
    link = np.full(8, 10.0)
    link[1] = 1e-3
    with pytest.raises(TransmissionConfigError, match="transmission.joints.J1.stiffness_nm_per_rad"):
        TransmissionModel.from_config(config, H, link_inertia=link)
    with pytest.raises(TransmissionConfigError, match="control period must be a finite number > 0 s"):
        TransmissionModel.from_config(config, float("nan"))
    assert TransmissionModel.from_config(config, H, link_inertia=np.full(8, 0.11)).n == 8
