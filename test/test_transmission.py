"""Cable transmissions without the simulator: coupling, integrator at 1 kHz, Dahl friction."""

import math

import numpy as np
import pytest
from transmission_helpers import H, RigidLinks, one_joint, run, without_link_friction

from dexter_model import transmission_statics as compliance
from dexter_model.coupling import Coupling, Crossing
from dexter_driver.hardware.friction import DahlFriction
from dexter_driver.hardware.transmission import MAX_STEP_OMEGA, TransmissionModel, parameters_from_config
from dexter_model import RobotModel


@pytest.fixture(scope="module")
def config():
    return RobotModel.from_yaml("dexter").config


# --- coupling ------------------------------------------------------------------------


def test_configured_routing_gives_the_documented_coupling(config):
    _, coupling = parameters_from_config(config)
    C = coupling.matrix()
    expected = np.eye(8)
    for cable, crossed in {3: [2], 4: [2], 5: [2, 4], 6: [2, 4], 7: [2, 4, 6]}.items():
        expected[cable, crossed] = 1.0
    np.testing.assert_array_equal(C, expected)
    # J0, J1 geared and not crossed; C unit lower triangular on J2..J7.
    assert np.all(np.diag(C) == 1.0) and np.all(np.triu(C, 1) == 0.0)
    np.testing.assert_array_equal(C[:2, :], np.eye(8)[:2, :])
    np.testing.assert_array_equal(C[:, :2], np.eye(8)[:, :2])
    inverse = np.rint(np.linalg.inv(C))
    assert inverse[3, 2] == inverse[4, 2] == inverse[5, 4] == inverse[6, 4] == inverse[7, 6] == -1.0
    assert np.count_nonzero(inverse - np.eye(8)) == 5


def test_plain_float_products_equal_the_matrix_ones(config):
    _, coupling = parameters_from_config(config)
    C = coupling.matrix()
    rng = np.random.default_rng(3)
    for v in rng.normal(size=(20, 8)):
        x = v.tolist()
        np.testing.assert_allclose(coupling.apply(x), C @ v, atol=1e-15)
        np.testing.assert_allclose(coupling.apply_transpose(x), C.T @ v, atol=1e-15)
        np.testing.assert_allclose(coupling.solve(x), np.linalg.solve(C, v), atol=1e-14)
        np.testing.assert_allclose(coupling.solve_transpose(x), np.linalg.solve(C.T, v), atol=1e-14)
        # C^-1 decoupling round trip, both ways
        np.testing.assert_allclose(coupling.solve(coupling.apply(x)), v, atol=1e-14)
        np.testing.assert_allclose(coupling.apply_transpose(coupling.solve_transpose(x)), v, atol=1e-14)


def test_a_figure_of_eight_crossing_enters_with_minus_one():
    coupling = Coupling(3, [Crossing(2, 1, -1.0)])
    np.testing.assert_array_equal(coupling.matrix(), [[1, 0, 0], [0, 1, 0], [0, -1, 1]])
    assert coupling.solve([0.0, 0.1, 0.0]) == pytest.approx([0.0, 0.1, 0.1])


def test_encoders_read_the_link_angles_through_c_inverse(config):
    model = TransmissionModel.from_config(config, H)
    q = np.radians([10.0, -20.0, 30.0, 5.0, -40.0, 15.0, 25.0, -35.0])
    model.reset(q)
    # no load: no stretch, so the motor angles decouple back to the link angles exactly
    np.testing.assert_allclose(model.joint_reading(), q, atol=1e-15)
    np.testing.assert_allclose(model.motor_angle, model.params.reduction * (model.coupling.matrix() @ q),
                               atol=1e-12)


def test_turning_only_the_j2_motor_moves_j3_to_j7_as_c_says(config):
    model = TransmissionModel.from_config(without_link_friction(config, motor_coulomb=0.0), H)
    links = RigidLinks([6.0, 1.5, 0.8, 0.05, 0.14, 0.01, 0.01, 0.01])
    model.reset(links.q)
    C = model.coupling.matrix()
    turn = 0.05  # rad of J2's transmission angle, theta_2 = k_2 * turn at the motor
    target = np.zeros(8)
    target[2] = turn
    # a stiff PD on each motor angle, applied as motor torques u (joint torques C^T u)
    for _ in range(8000):
        u = 200.0 * model.params.reflected_inertia * (target - model.phi) \
            - 20.0 * model.params.reflected_inertia * np.asarray(model.omega)
        links.step(model.step((C.T @ u).tolist(), links.q.tolist(), links.qd.tolist()))
    np.testing.assert_allclose(model.phi, target, atol=1e-7)
    expected = np.linalg.solve(C, target)  # J2 +turn, J3 and J4 -turn, J5..J7 unmoved
    np.testing.assert_allclose(expected, [0, 0, turn, -turn, -turn, 0, 0, 0], atol=1e-15)
    np.testing.assert_allclose(links.q, expected, atol=1e-7)


def test_reset_under_load_starts_the_links_in_equilibrium(config):
    model = TransmissionModel.from_config(config, H)
    q = np.radians([0.0, 30.0, 20.0, 0.0, 40.0, 0.0, 30.0, 0.0])
    load = np.array([0.0, 30.0, 20.0, 1.0, 6.0, 0.5, 1.0, 0.3])
    model.reset(q, link_load=load)
    # the servo asks the holding torque in joint coordinates; at rest the links receive exactly that
    link_torque = model.step(load.tolist(), q.tolist(), [0.0] * 8)
    np.testing.assert_allclose(link_torque, load, atol=1e-9)
    np.testing.assert_allclose(model.omega, 0.0, atol=1e-12)
    # the encoders read q plus the cables' stretch seen through C^-1: (C^T K C)^-1 load
    np.testing.assert_allclose(np.asarray(model.joint_reading()) - q,
                               compliance.joint_deflection(load, model.params.stiffness, model.coupling.matrix()),
                               atol=1e-12)


# --- integrator ------------------------------------------------------------------------


def stiffest(config):
    """K and reflected motor inertia of the configured joint with the highest motor-side frequency."""
    params, _ = parameters_from_config(config)
    j = int(np.argmax(params.stiffness / params.reflected_inertia))
    return float(params.stiffness[j]), float(params.reflected_inertia[j])


@pytest.mark.parametrize("step_omega", [0.7, 1.12, MAX_STEP_OMEGA])
def test_energy_of_the_stiffest_transmission_does_not_grow_at_1khz(config, step_omega):
    """Motor and link on the stiffest cable, undamped: symplectic Euler keeps its modified energy exactly."""
    K, B = stiffest(config)
    # the link inertia that puts the two-mass mode at h w = step_omega (1.12: the configured arm's worst)
    J = 1.0 / ((step_omega / H) ** 2 / K - 1.0 / B)
    assert J > 0
    model = one_joint(K, B)
    links = RigidLinks([J], q=[1e-3])  # start with the cable stretched by 1 mrad
    model.reset([0.0])
    S = np.array([[K, -K], [-K, K]])  # stiffness on x = (link, motor)
    mass = np.diag([J, B])
    energy, modified = [], []
    for _ in range(30000):
        links.step(model.step([0.0], links.q.tolist(), links.qd.tolist()))
        x = np.array([links.q[0], model.phi[0]])
        v = np.array([links.qd[0], model.omega[0]])
        e = 0.5 * v @ mass @ v + 0.5 * x @ S @ x
        energy.append(e)
        modified.append(e - 0.5 * H * v @ S @ x)  # the exact invariant of kick-then-drift Euler on a linear system
    energy, modified = np.array(energy), np.array(modified)
    e0 = 0.5 * K * 1e-6
    np.testing.assert_allclose(modified, modified[0], rtol=1e-9)
    assert modified[0] == pytest.approx(e0, rel=1e-12)
    # the true energy oscillates about it and does not drift over 30 s (thousands of periods)
    assert energy[-3000:].max() == pytest.approx(energy[:3000].max(), rel=1e-4)  # peaks sampled at 1 kHz
    assert energy[-3000:].mean() == pytest.approx(energy[:3000].mean(), rel=1e-3)


def test_damped_energy_decays_at_the_analytic_rate(config):
    K, B = stiffest(config)
    J = 0.15
    mu = J * B / (J + B)
    omega = math.sqrt(K / mu)
    zeta = 0.05
    model = one_joint(K, B, D=2 * zeta * math.sqrt(K * mu))
    links = RigidLinks([J], q=[1e-3])
    model.reset([0.0])
    energy = run(model, links, 1000)
    period = int(round(2 * math.pi / omega / H))
    peaks = np.array([energy[i:i + period].max() for i in range(0, len(energy) - period, period)])
    assert np.all(np.diff(peaks) < 0), "energy must fall every period"
    t = 0.5
    expected = math.exp(-2 * zeta * omega * t)
    assert energy[int(t / H)] / energy[0] == pytest.approx(expected, rel=0.15)


def ring_frequency(signal):
    """Frequency (Hz) from the mean spacing of upward zero crossings."""
    s = np.asarray(signal) - np.mean(signal)
    up = np.flatnonzero((s[:-1] < 0) & (s[1:] >= 0))
    exact = up + s[up] / (s[up] - s[up + 1])  # linear interpolation between the samples
    return 1.0 / (np.mean(np.diff(exact)) * H)


def discrete(omega):
    """Frequency (rad/s) at which symplectic Euler at period H rings for a mode of ``omega``."""
    return 2.0 / H * math.asin(H * omega / 2.0)


def test_a_free_motor_and_its_link_ring_at_sqrt_k_over_the_reduced_inertia():
    K, B, J = 20000.0, 0.46, 0.5
    model = one_joint(K, B)
    links = RigidLinks([J], q=[1e-3])
    model.reset([0.0])
    trace = []
    for _ in range(2000):
        links.step(model.step([0.0], links.q.tolist(), links.qd.tolist()))
        trace.append(links.q[0])
    omega = float(compliance.ringing_frequency(K, J, B))
    assert omega == pytest.approx(math.sqrt(K * (1 / J + 1 / B)))
    assert ring_frequency(trace) == pytest.approx(omega / (2 * math.pi), rel=5e-3)
    # symplectic Euler rings at (2/h) asin(h w / 2): 0.35 % fast at this h w = 0.29
    assert ring_frequency(trace) == pytest.approx(discrete(omega) / (2 * math.pi), rel=2e-4)


def test_a_motor_held_by_its_stiction_leaves_the_link_ringing_at_sqrt_k_over_j():
    K, B, J = 300.0, 0.0138, 0.0036
    model = one_joint(K, B, fc=10.0)  # stiction well above the cable torque
    links = RigidLinks([J], q=[1e-3])
    model.reset([0.0])
    trace = []
    for _ in range(2000):
        links.step(model.step([0.0], links.q.tolist(), links.qd.tolist()))
        trace.append(links.q[0])
    assert model.phi == [0.0] and model.omega == [0.0]
    omega = float(compliance.ringing_frequency(K, J))
    assert ring_frequency(trace) == pytest.approx(omega / (2 * math.pi), rel=5e-3)
    assert ring_frequency(trace) == pytest.approx(discrete(omega) / (2 * math.pi), rel=2e-4)


def test_motor_torque_saturates_and_stiction_holds_below_breakaway():
    model = one_joint(1000.0, 0.1, fc=2.0, limit=5.0)
    model.reset([0.0])
    model.step([50.0], [0.0], [0.0])
    assert model.motor_torque == [5.0]
    model.reset([0.0])
    for _ in range(100):
        model.step([1.9], [0.0], [0.0])  # below the 2 N m of Coulomb friction: the motor does not move
    assert model.phi == [0.0] and model.omega == [0.0]
    model.step([2.5], [0.0], [0.0])
    assert model.omega[0] == pytest.approx(H * 0.5 / 0.1)


# --- friction ---------------------------------------------------------------------------


def dahl_loop(fc, sigma, amplitude, cycles=12, samples=2000):
    friction = DahlFriction([fc], [sigma])
    friction.reset([0.0])
    x = amplitude * np.sin(np.linspace(0.0, 2 * np.pi * cycles, cycles * samples + 1))
    force = np.array([friction.update([v])[0] for v in x])
    return x[-samples - 1:], force[-samples - 1:]


def test_dahl_hysteresis_loop_has_the_analytic_peak_and_area():
    fc, sigma = 0.2, 15.0  # the J7 values of the configuration
    for amplitude in (0.005, 0.02, 0.1):  # below, near and well above the presliding range Fc / sigma
        x, force = dahl_loop(fc, sigma, amplitude)
        assert np.max(np.abs(force)) <= fc
        assert np.max(force) == pytest.approx(DahlFriction.loop_peak(fc, sigma, amplitude), rel=1e-3)
        area = -np.trapezoid(force, x) if hasattr(np, "trapezoid") else -np.trapz(force, x)
        # the last cycle runs x: 0 -> A -> -A -> 0; the loop area is the energy lost in it
        assert abs(area) == pytest.approx(DahlFriction.loop_energy(fc, sigma, amplitude), rel=1e-2)


def test_dahl_loop_shape_rising_branch_above_falling_branch():
    fc, sigma, amplitude = 0.2, 15.0, 0.05
    x, force = dahl_loop(fc, sigma, amplitude)
    rising = np.gradient(x) > 0
    grid = np.linspace(-0.9 * amplitude, 0.9 * amplitude, 50)
    up = np.interp(grid, *zip(*sorted(zip(x[rising], force[rising]))))
    down = np.interp(grid, *zip(*sorted(zip(x[~rising], force[~rising]))))
    assert np.all(up > down)  # friction follows the motion: positive torque while moving forward
    assert np.all(np.diff(up) > 0) and np.all(np.diff(down) > 0)
    # from rest, the first small displacement meets the rest stiffness sigma
    friction = DahlFriction([fc], [sigma])
    friction.reset([0.0])
    assert friction.update([1e-6])[0] == pytest.approx(sigma * 1e-6, rel=1e-4)


def test_dahl_update_depends_on_the_displacement_only():
    one, two = DahlFriction([0.3], [20.0]), DahlFriction([0.3], [20.0])
    one.reset([0.0])
    two.reset([0.0])
    one.update([0.01])
    for x in np.linspace(0.0, 0.01, 11)[1:]:
        two.update([float(x)])
    assert one.torque[0] == pytest.approx(two.torque[0], rel=1e-12)


def test_dahl_refuses_bad_parameters():
    with pytest.raises(ValueError, match=">= 0 N m"):
        DahlFriction([-0.1], [10.0])
    with pytest.raises(ValueError, match="> 0 N m/rad"):
        DahlFriction([0.1], [0.0])
