"""Fidelity experiments of the cable-driven arm on the driver core (no ROS): sag, repeatability, coupling,
ringing, elasticity compensation. ``bench/bench_fidelity.py`` prints them, ``test/test_fidelity.py`` checks them.

Each function builds its own :class:`~dexter_driver.hardware.core.DriverCore`
(``transmission="cable"``), runs it in simulated time and returns what it
measured: the *true* link state (the simulation's ground truth) beside the
*encoder* reading the driver reports.
"""

import copy

import numpy as np
import pybullet
from scipy.optimize import curve_fit

from dexter_driver.hardware.core import DriverCore
from dexter_model import RobotModel, transmission_statics
from dexter_model.transmission_params import parameters_from_config

from .closed_loop import make_setup, plan_joint, run_move

#: The sag pose: the arm stretched horizontally along -y, the pitch axes J2, J4, J6 horizontal, deg.
STRETCHED_DEG = [0.0, 90.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0]


def default_model():
    """The Dexter's model."""
    return RobotModel.from_yaml("dexter")


def without_link_friction(model):
    """A model whose configuration has no link-side (Dahl) friction."""
    config = copy.deepcopy(model.config)
    for entry in config["transmission"]["joints"].values():
        entry["link_coulomb_nm"] = 0.0
    return RobotModel(config)


def tip(model, q):
    """End-effector position, m."""
    return model.fk(np.asarray(q, dtype=float))[:3, 3]


def hold(core, seconds):
    """Step the core ``seconds`` of sim time; returns the (encoder, true) joint angles, (steps, n) each."""
    encoder, true = [], []
    for _ in range(int(round(seconds * core.rate))):
        m = core.step()
        encoder.append(m.values[0])
        true.append(m.truth[0])
    return np.array(encoder), np.array(true)


def spread(points):
    """Largest distance of the points from their mean (same unit)."""
    points = np.asarray(points, dtype=float)
    return float(np.max(np.linalg.norm(points - points.mean(axis=0), axis=1)))


# --- sag --------------------------------------------------------------------------------------


def sag_model(model):
    """Static model of the payload's sag at the stretched pose, ``J (C^T K C)^-1 J^T F`` (m, 3 rows)."""
    params, coupling = parameters_from_config(model.config)
    q = np.radians(STRETCHED_DEG)
    T = model.fk(q)
    spec = model.config["payload"]
    com = T[:3, 3] + T[:3, :3] @ (np.asarray(spec["com_mm"], dtype=float) / 1000.0)
    wrench = transmission_statics.point_mass_wrench(float(spec["mass_kg"]), com, T[:3, 3])
    return transmission_statics.static_deflection(model.jacobian(q), wrench, params.stiffness, coupling.matrix())[:3]


def sag(model, seconds=3.0):
    """Hold the stretched arm, released on unstretched cables, with and without the payload.

    Returns
    -------
    dict
        ``payload_sag`` (3,) m: true tip minus encoder tip with the payload minus without (the payload's
        share of the sag); ``total_sag`` m: the same with the payload alone (links + payload);
        ``encoder_error`` m: largest distance of the encoder tip from the target.
    """
    target = np.radians(STRETCHED_DEG)
    gaps, errors = {}, []
    for payload in (False, True):
        core = DriverCore(model, payload=payload)
        try:
            core.reset(target, settled=False)
            encoder, true = hold(core, seconds)
        finally:
            core.close()
        gaps[payload] = tip(model, true[-1]) - tip(model, encoder[-1])
        errors.append(np.linalg.norm(tip(model, encoder[-1]) - tip(model, target)))
    return {"payload_sag": gaps[True] - gaps[False], "total_sag": float(np.linalg.norm(gaps[True])),
            "encoder_error": float(max(errors))}


# --- repeatability ------------------------------------------------------------------------------


def quintic(core, start, target, seconds):
    """Command the core along a quintic from ``start`` to ``target`` (rad) in one horizon; step through it."""
    steps = int(round(seconds * core.rate))
    s = np.arange(1, steps + 1) / steps
    blend = 10 * s ** 3 - 15 * s ** 4 + 6 * s ** 5
    rate = (30 * s ** 2 - 60 * s ** 3 + 30 * s ** 4) / seconds
    start, target = np.asarray(start, dtype=float), np.asarray(target, dtype=float)
    positions = start + blend[:, None] * (target - start)
    velocities = rate[:, None] * (target - start)
    effort = np.array([core.sim.gravity_torque(q) for q in positions[::10]]).repeat(10, axis=0)[:steps]
    reason = core.command(core.time, s * seconds, positions.ravel(), velocities.ravel(), effort.ravel())
    if reason:
        raise RuntimeError(reason)
    for _ in range(steps):
        core.step()
    core.hold(positions[-1])  # the end of the move, as the controller's final hold


def repeatability(model, approaches=20, spread_deg=8.0, settle=1.5, seed=7):
    """Approach home ``approaches`` times, each from a random joint-space direction (offsets of up to
    +-``spread_deg`` on every joint), on quintics of the reference; the final tips.

    Returns
    -------
    dict
        ``true_spread``, ``encoder_spread`` (m, largest distance from the mean), ``encoder_to_target`` (m).
    """
    core = DriverCore(model)
    try:
        target = model.home
        rng = np.random.default_rng(seed)
        true_tips, encoder_tips = [], []
        for _ in range(approaches):
            away = target + np.radians(rng.uniform(-spread_deg, spread_deg, model.n))
            quintic(core, target, away, 1.0)
            hold(core, 0.3)
            quintic(core, away, target, 1.0)
            encoder, true = hold(core, settle)
            true_tips.append(tip(model, true[-1]))
            encoder_tips.append(tip(model, encoder[-1]))
    finally:
        core.close()
    encoder_tips = np.array(encoder_tips)
    return {"true_spread": spread(true_tips), "encoder_spread": spread(encoder_tips),
            "encoder_to_target": float(np.max(np.linalg.norm(encoder_tips - tip(model, target), axis=1)))}


# --- coupling -----------------------------------------------------------------------------------


def turn_one_motor(model, joint=2, angle_deg=5.0, seconds=1.5):
    """Turn only the transmission of ``joint`` by ``angle_deg`` (its motor angle over its reduction).

    The encoder reference is ``q + C^-1 e_joint angle``. Returns ``(true link change, motor-side change,
    C^-1 e_joint angle, static prediction, friction band)`` in rad, each (n,), the true change measured
    against the start's; the static prediction is ``C^-1 e_joint angle`` less the change of the links' sag
    under gravity, ``(C^T K C)^-1 (g(q_end) - g(q_start))``; the links rest within the friction band
    ``|(C^T K C)^-1| Fc`` of it (Dahl friction holds each link up to its Coulomb torque ``Fc``).
    """
    core = DriverCore(model)
    try:
        C = core.drive.coupling.matrix()
        compliance = transmission_statics.joint_compliance(core.drive.params.stiffness, C)
        step = np.zeros(model.n)
        step[joint] = np.radians(angle_deg)
        expected = np.linalg.solve(C, step)
        hold(core, 0.2)
        true0, phi0 = core.measurement().true_position, np.array(core.drive.phi)
        q0 = core.measurement().position
        quintic(core, q0, q0 + expected, 1.0)
        hold(core, seconds)
        true1 = core.measurement().true_position
        sag_change = compliance @ (core.sim.gravity_torque(true1) - core.sim.gravity_torque(true0))
        band = np.abs(compliance) @ core.drive.params.link_coulomb
        return true1 - true0, np.array(core.drive.phi) - phi0, expected, expected - sag_change, band
    finally:
        core.close()


def move_one_joint(model, joint=2, angle_deg=5.0):
    """A joint move (planner + controller + driver core) changing only ``joint``; true change of every joint, rad."""
    setup = make_setup(model=model)
    try:
        q0 = setup.core.measurement().position.copy()
        true0 = setup.core.measurement().true_position
        goal = q0.copy()
        goal[joint] += np.radians(angle_deg)
        trace = run_move(setup, plan_joint(setup, goal, 1.0), settle_s=1.0)
        if not trace.succeeded:
            raise RuntimeError(trace.status.message)
        return trace.final_q_true - true0
    finally:
        setup.close()


# --- ringing ------------------------------------------------------------------------------------


def dominant_frequency(t, signal, low_hz=3.0):
    """Frequency (Hz) and decay rate (1/s) of the strongest oscillation above ``low_hz`` in ``signal``.

    The peak of the zero-padded, windowed spectrum, refined by a least-squares fit of a damped sinusoid
    (kept when it stays within 30 % of the peak)."""
    x = np.asarray(signal, dtype=float)
    x = x - np.polyval(np.polyfit(t, x, 2), t)
    pad = 16 * len(x)
    spectrum = np.abs(np.fft.rfft(x * np.hanning(len(x)), pad))
    freqs = np.fft.rfftfreq(pad, t[1] - t[0])
    band = freqs > low_hz
    f0 = freqs[band][np.argmax(spectrum[band])]

    def ring(tt, amp, decay, f, phase, c0, c1):
        return amp * np.exp(-decay * tt) * np.cos(2 * np.pi * f * tt + phase) + c0 + c1 * tt

    try:
        popt, _ = curve_fit(ring, t, x, p0=[np.max(np.abs(x)), 5.0, f0, 0.0, 0.0, 0.0], maxfev=20000)
        if abs(popt[2] - f0) < 0.3 * f0:
            return abs(float(popt[2])), float(popt[1])
    except RuntimeError:
        pass
    return float(f0), float("nan")


def locked_modes(core, q):
    """Predicted ringing frequencies (Hz, ascending) at ``q``: the links on the cables with the motors held
    (generalised eigenvalues of ``C^T K C`` against ``M(q)``)."""
    M = np.array(pybullet.calculateMassMatrix(core.sim.body, list(map(float, q)), physicsClientId=core.sim.client))
    return transmission_statics.modal_frequencies(M, core.drive.params.stiffness, core.drive.coupling.matrix()) \
        / (2 * np.pi)


def stop_and_ring(model, joint=4, seconds_after=1.0):
    """Drive ``joint`` at full speed from home, stop it at its acceleration limit; the ring of the true tip.

    Returns
    -------
    dict
        ``frequency`` Hz and ``decay`` 1/s of the true tip about the encoder tip after the stop,
        ``amplitude`` m, ``modes`` the predicted locked-motor modes (Hz) at the final pose,
        ``predicted`` the mode nearest the measured frequency, ``time`` s and ``elastic`` m (the trace
        along its main axis, for the figure).
    """
    core = DriverCore(model)
    try:
        h = core.period
        v, a = model.limits.velocity[joint], model.limits.acceleration[joint]
        ramp, cruise = int(round(v / a / h)), int(round(0.6 / h))
        speed = np.concatenate([np.arange(1, ramp + 1) * a * h, np.full(cruise, v),
                                v - np.arange(1, ramp + 1) * a * h])
        speed = np.clip(speed, 0.0, v)
        q0 = core.measurement().position.copy()
        positions = np.tile(q0, (speed.size, 1))
        positions[:, joint] += np.cumsum(speed) * h
        velocities = np.zeros_like(positions)
        velocities[:, joint] = speed
        times = h * np.arange(1, speed.size + 1)
        effort = np.array([core.sim.gravity_torque(q) for q in positions])
        reason = core.command(core.time, times, positions.ravel(), velocities.ravel(), effort.ravel())
        if reason:
            raise RuntimeError(reason)
        for _ in range(speed.size):
            core.step()
        core.hold(positions[-1])
        encoder, true = hold(core, seconds_after)
        modes = locked_modes(core, true[-1])
    finally:
        core.close()
    elastic = np.array([tip(model, a) - tip(model, b) for a, b in zip(true, encoder)])
    elastic -= elastic[-200:].mean(axis=0)
    axis = np.linalg.svd(elastic, full_matrices=False)[2][0]
    trace = elastic @ axis
    t = np.arange(len(trace)) * h
    frequency, decay = dominant_frequency(t, trace)
    return {"frequency": frequency, "decay": decay, "amplitude": float(np.max(np.abs(trace))), "modes": modes,
            "predicted": float(modes[np.argmin(np.abs(modes - frequency))]), "time": t, "elastic": trace}


# --- elasticity compensation ----------------------------------------------------------------------


def compensated_error(model, payload, compensation=True, goal_deg=STRETCHED_DEG, settle_s=3.0, average_s=0.5):
    """A joint move home -> ``goal_deg`` through planner, controller and driver core, the controller knowing
    the payload; the static pose error at the end, m.

    Returns ``(true, encoder)``: the distance from the goal's tip of the true tip and of the encoder tip,
    each averaged over the last ``average_s`` of ``settle_s`` held after the motion succeeded (the cable
    modes ring down slowly: a damping ratio of some 2 %)."""
    setup = make_setup(model=model, payload=payload, elasticity_compensation=compensation)
    try:
        goal = np.radians(goal_deg)
        trace = run_move(setup, plan_joint(setup, goal, 1.0), settle_s=settle_s)
        if not trace.succeeded:
            raise RuntimeError(trace.status.message)
        last = int(round(average_s * setup.core.rate))
        target = tip(model, goal)
        true = np.mean([tip(model, q) for q in trace.settle_q_true[-last:]], axis=0)
        encoder = np.mean([tip(model, q) for q in trace.settle_q_encoder[-last:]], axis=0)
        return float(np.linalg.norm(true - target)), float(np.linalg.norm(encoder - target))
    finally:
        setup.close()
