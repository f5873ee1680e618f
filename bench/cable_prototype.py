"""Prototype servo loop of the cable-driven arm: PyBullet links, elastic transmissions, motor encoders, PID.

The loop the driver will run in its ``cable`` mode, built from the existing
pieces without touching them: each control period reads the true link state
from PyBullet, quantises the *motor* angles with the encoders, decouples them
(``q_enc = C^-1 theta / k``), runs the joint PID on ``q_enc``, lets the
transmission model turn the PID torques into motor torques, advance the
motors and return the cable torques on the links, and steps PyBullet with
those.

Run as a script it prints the figures of the phase-1 check: the sag of the
stretched arm against the static model, the ringing after a stop against the
predicted frequencies, a joint-space repeatability estimate and the cost of
one step::

    .venv/bin/python bench/cable_prototype.py [--quick]
"""

from __future__ import annotations

import argparse
import copy
import sys
import time
from pathlib import Path

import numpy as np
import pybullet

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from dexter_driver.hardware.encoder import Encoders  # noqa: E402
from dexter_driver.hardware import compliance  # noqa: E402
from dexter_driver.hardware.transmission import TransmissionModel  # noqa: E402
from dexter_driver.hardware.pid import JointPid, PidGains  # noqa: E402
from dexter_driver.hardware.sim import ArmSimulation  # noqa: E402
from dexter_model import RobotModel  # noqa: E402

STRETCHED_DEG = [0.0, 90.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0]  # arm along -y, pitch axes J2, J4, J6 horizontal


def without_friction(config):
    """A copy of ``config`` with the link-side (Dahl) friction switched off."""
    config = copy.deepcopy(config)
    for entry in config["transmission"]["joints"].values():
        entry["link_coulomb_nm"] = 0.0
    return config


def servo_gains(config, payload=False, rigid_design=False):
    """PID gains of the cable model (``transmission.pid``) or of the rigid arm (``driver.pid``), payload scaled."""
    model = RobotModel(config)
    section = config["driver"] if rigid_design else config["transmission"]
    gains = PidGains.from_config(section["pid"], model.joint_names, model.limits.effort)
    return gains.scaled(section["payload_gain_scale"]) if payload else gains


class CableLoop:
    """Servo loop of the cable arm at ``rate`` Hz, one PyBullet step per period (default gains: the cable model's)."""

    def __init__(self, config, payload=False, rate=1000.0, gains=None):
        self.model = RobotModel(config)
        self.n = self.model.n
        self.period = 1.0 / rate
        self.sim = ArmSimulation(self.model, self.period, payload=payload)
        self.transmission = TransmissionModel.from_config(config, self.period)
        self.coupling = self.transmission.coupling
        enc = config["encoders"]
        driver = config["driver"]
        self.encoders = Encoders(enc["resolution_counts_per_turn"], enc["reduction_ratio"], self.period,
                                 float(driver["velocity_filter_cutoff_hz"]))
        if gains is None:
            gains = servo_gains(config, payload)
        self.pid = JointPid(gains, self.period)
        self._body, self._joints, self._client = self.sim.body, self.sim.joint_indices, self.sim.client
        self.q_enc = None

    def link_state(self):
        """True link angles and rates (lists), rad and rad/s."""
        states = pybullet.getJointStates(self._body, self._joints, physicsClientId=self._client)
        return [s[0] for s in states], [s[1] for s in states]

    def reset(self, q_encoder, settled=True):
        """Start with the encoders reading ``q_encoder`` (rad), the PID preloaded with the holding torque.

        ``settled``: links at their static rest under gravity (cables stretched);
        otherwise links at ``q_encoder`` with slack-free, unstretched cables, so
        that they sag under gravity once the loop runs.
        """
        q_encoder = np.asarray(q_encoder, dtype=float)
        C = self.coupling.matrix()
        K = self.transmission.params.stiffness
        if settled:
            rest = compliance.equilibrium(q_encoder, self.sim.gravity_torque, K, C)
            if not rest.success:
                raise RuntimeError(rest.reason)
            q_link = rest.q
            load = self.sim.gravity_torque(q_link)
        else:
            q_link, load = q_encoder, None
        self.sim.reset(q_link)
        self.transmission.reset(q_link, link_load=load)
        self.encoders.reset(self.transmission.phi)
        self.q_enc = self.coupling.solve(self.encoders.position.tolist())
        self.pid.reset(self.q_enc, integral_torque=self.sim.gravity_torque(q_link))

    def step(self, reference, reference_velocity=None, feedforward=None):
        """One control period; returns the encoder joint angles and the true link angles at its start."""
        zeros = [0.0] * self.n
        q, qd = self.link_state()
        phi, phid = self.encoders.read(self.transmission.phi)
        q_enc, qd_enc = self.coupling.solve(phi), self.coupling.solve(phid)
        torque = self.pid.update(reference, reference_velocity or zeros, q_enc, qd_enc, feedforward or zeros)
        self.sim.step(self.transmission.step(torque, q, qd))
        self.q_enc = q_enc
        return q_enc, q

    def hold(self, reference, seconds):
        """Hold ``reference`` (rad) for ``seconds``; returns the (encoder, true) angle traces, (steps, n) each."""
        reference = list(map(float, reference))
        trace = [self.step(reference) for _ in range(int(round(seconds / self.period)))]
        return np.array([t[0] for t in trace]), np.array([t[1] for t in trace])

    def close(self):
        self.sim.close()


def tip(model, q):
    """End-effector position, m."""
    return model.fk(q)[:3, 3]


def sag(config, payload, friction=True, seconds=3.0, gains=None):
    """Hold the stretched arm from unstretched cables; returns (true tip, encoder tip, q_true, q_enc) at the end."""
    config = config if friction else without_friction(config)
    loop = CableLoop(config, payload=payload, gains=gains)
    try:
        q0 = np.radians(STRETCHED_DEG)
        loop.reset(q0, settled=False)
        enc, true = loop.hold(q0, seconds)
        return tip(loop.model, true[-1]), tip(loop.model, enc[-1]), true[-1], enc[-1]
    finally:
        loop.close()


def sag_model(config):
    """Static model of the payload sag at the stretched pose: J (C^T K C)^-1 J^T F, m."""
    model = RobotModel(config)
    loop = CableLoop(config)
    try:
        params, C = loop.transmission.params, loop.coupling.matrix()
    finally:
        loop.close()
    q = np.radians(STRETCHED_DEG)
    T = model.fk(q)
    spec = config["payload"]
    com = T[:3, 3] + T[:3, :3] @ (np.asarray(spec["com_mm"], dtype=float) / 1000.0)
    wrench = compliance.point_mass_wrench(float(spec["mass_kg"]), com, T[:3, 3])
    return compliance.static_deflection(model.jacobian(q), wrench, params.stiffness, C)[:3]


def stop_from_full_speed(config, joint, q_start_deg, payload=False, seconds_after=0.6, friction=True, gains=None):
    """Drive ``joint`` at its full speed, stop it at its acceleration limit; returns the traces after the stop.

    Returns
    -------
    tuple
        (time after the stop s, true tip positions m (steps, 3), true angles, encoder angles, loop period s).
    """
    config = config if friction else without_friction(config)
    loop = CableLoop(config, payload=payload, gains=gains)
    try:
        model = loop.model
        q = np.radians(q_start_deg)
        loop.reset(q)
        loop.hold(q, 0.3)
        v, a = model.limits.velocity[joint], model.limits.acceleration[joint]
        h = loop.period
        reference = q.copy()
        velocity = 0.0
        cruise = int(0.6 / h)
        # accelerate, cruise, decelerate at the limit (a trapezoid), then hold
        for phase, steps in ((+1, int(v / a / h)), (0, cruise), (-1, int(v / a / h))):
            for _ in range(steps):
                velocity = min(max(velocity + phase * a * h, 0.0), v)
                reference[joint] += velocity * h
                rv = np.zeros(model.n)
                rv[joint] = velocity
                loop.step(reference.tolist(), rv.tolist())
        enc, true = loop.hold(reference, seconds_after)
        tips = np.array([tip(model, qt) for qt in true])
        return np.arange(len(tips)) * h, tips, true, enc, h
    finally:
        loop.close()


def dominant_frequency(t, signal, low_hz=5.0):
    """Frequency (Hz) and decay rate (1/s) of the strongest oscillation above ``low_hz`` in ``signal``.

    The peak of the zero-padded, windowed spectrum, refined by fitting a damped
    sinusoid (the fit is kept when it stays within 30 % of the peak)."""
    from scipy.optimize import curve_fit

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
            return abs(popt[2]), popt[1]
    except RuntimeError:
        pass
    return f0, float("nan")


def predicted_frequencies(config, q, payload=False):
    """Ringing frequencies (Hz) at ``q``: the coupled modes of the links on the cables with the motors locked
    (generalised eigenvalues of C^T K C against M(q)), and the per-transmission sqrt(K / J) and sqrt(K (1/J + 1/B))."""
    loop = CableLoop(config, payload=payload)
    try:
        M = np.array(pybullet.calculateMassMatrix(loop.sim.body, list(map(float, q)),
                                                  physicsClientId=loop.sim.client))
        params, C = loop.transmission.params, loop.coupling.matrix()
    finally:
        loop.close()
    J = compliance.transmission_inertia(M, C)
    modes = compliance.modal_frequencies(M, params.stiffness, C) / (2 * np.pi)
    locked = compliance.ringing_frequency(params.stiffness, J) / (2 * np.pi)
    free = compliance.ringing_frequency(params.stiffness, J, params.reflected_inertia) / (2 * np.pi)
    return modes, locked, free


def elastic_ring(config, joint, gains=None, payload=False):
    """Stop ``joint`` from full speed at home; the ring of the true tip about the encoder tip.

    Returns (frequency Hz, decay 1/s, peak amplitude m, locked coupled modes Hz at the final pose,
    per-joint sqrt(K/J) Hz)."""
    model = RobotModel(config)
    t, tips, true, enc, h = stop_from_full_speed(config, joint, np.degrees(model.home), payload=payload,
                                                 seconds_after=1.0, gains=gains)
    elastic = np.array([tip(model, a) - tip(model, b) for a, b in zip(true, enc)])
    elastic -= elastic[-200:].mean(axis=0)
    axis = np.linalg.svd(elastic, full_matrices=False)[2][0]
    f, decay = dominant_frequency(t, elastic @ axis)
    modes, locked, _ = predicted_frequencies(config, true[-1], payload)
    return f, decay, float(np.max(np.abs(elastic @ axis))), modes, locked


def quintic_approach(loop, start, target, seconds=1.0):
    """Move the reference from ``start`` to ``target`` (rad) on a quintic with its velocity reference."""
    steps = int(round(seconds / loop.period))
    start, target = np.asarray(start, dtype=float), np.asarray(target, dtype=float)
    for i in range(1, steps + 1):
        s = i / steps
        blend = 10 * s ** 3 - 15 * s ** 4 + 6 * s ** 5
        rate = (30 * s ** 2 - 60 * s ** 3 + 30 * s ** 4) / seconds
        loop.step((start + blend * (target - start)).tolist(), (rate * (target - start)).tolist())


def repeatability(config, approaches=20, gains=None, spread_deg=8.0, settle=1.5, seed=7):
    """Approach home ``approaches`` times from random joint offsets (+-``spread_deg``); spreads of the final tip.

    Returns (true spread m, encoder spread m, largest encoder distance to the target m): spreads are the
    largest distance from the mean position."""
    loop = CableLoop(config, gains=gains)
    try:
        model = loop.model
        target = model.home
        loop.reset(target)
        rng = np.random.default_rng(seed)
        true_tips, enc_tips = [], []
        for _ in range(approaches):
            away = target + np.radians(rng.uniform(-spread_deg, spread_deg, model.n))
            quintic_approach(loop, target, away)
            loop.hold(away, 0.3)
            quintic_approach(loop, away, target)
            enc, true = loop.hold(target, settle)
            true_tips.append(tip(model, true[-1]))
            enc_tips.append(tip(model, enc[-1]))
        T, E = np.array(true_tips), np.array(enc_tips)
        spread = lambda P: float(np.max(np.linalg.norm(P - P.mean(axis=0), axis=1)))  # noqa: E731
        return spread(T), spread(E), float(np.max(np.linalg.norm(E - tip(model, target), axis=1)))
    finally:
        loop.close()


def compensated_error(config, payload, friction=True, seconds=3.0, gains=None):
    """Hold the stretched arm on the pre-deflected reference q_goal + (C^T K C)^-1 g(q_goal), starting from
    unstretched cables at the goal; returns the distance of the true tip from the goal's tip at the end, m."""
    config = config if friction else without_friction(config)
    loop = CableLoop(config, payload=payload, gains=gains)
    try:
        goal = np.radians(STRETCHED_DEG)
        params, C = loop.transmission.params, loop.coupling.matrix()
        reference = compliance.pre_deflected_reference(goal, loop.sim.gravity_torque, params.stiffness, C)
        loop.reset(goal, settled=False)
        quintic_approach(loop, goal, reference, 0.5)
        _, true = loop.hold(reference, seconds)
        return float(np.linalg.norm(tip(loop.model, true[-1]) - tip(loop.model, goal)))
    finally:
        loop.close()


def step_cost(config, steps=5000):
    """Median thread-CPU time of one loop step and of the transmission step alone, us."""
    loop = CableLoop(config)
    try:
        q = loop.model.home
        loop.reset(q)
        reference = q.tolist()
        for _ in range(200):
            loop.step(reference)
        cpu = []
        for _ in range(steps):
            c0 = time.thread_time_ns()
            loop.step(reference)
            cpu.append(time.thread_time_ns() - c0)
        qs, qds = loop.link_state()
        torque = [0.0] * loop.n
        part = []
        for _ in range(steps):
            c0 = time.thread_time_ns()
            loop.transmission.step(torque, qs, qds)
            part.append(time.thread_time_ns() - c0)
        return float(np.median(cpu)) / 1e3, float(np.median(part)) / 1e3
    finally:
        loop.close()


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--quick", action="store_true", help="shorter runs")
    parser.add_argument("--rigid-gains", action="store_true", help="servo with driver.pid (the rigid arm's gains)")
    args = parser.parse_args(argv)
    config = RobotModel.from_yaml("dexter").config
    model = RobotModel(config)
    seconds = 3.0 if args.quick else 6.0
    gains = (lambda payload: servo_gains(config, payload, rigid_design=True)) if args.rigid_gains else \
        (lambda payload: None)
    print(f"servo gains: {'driver.pid (rigid design)' if args.rigid_gains else 'transmission.pid (motor side)'}")

    model_dx = sag_model(config)
    target = tip(model, np.radians(STRETCHED_DEG))
    print(f"sag of the 2 kg payload at q = {STRETCHED_DEG} deg, static model J (C^T K C)^-1 J^T F: "
          f"{np.round(model_dx * 1e3, 3)} mm, |dx| = {np.linalg.norm(model_dx) * 1e3:.3f} mm")
    for friction in (False, True):
        runs = {p: sag(config, p, friction, seconds, gains(p)) for p in (False, True)}
        dx = (runs[True][0] - runs[True][1]) - (runs[False][0] - runs[False][1])
        err = np.linalg.norm(dx - model_dx) / np.linalg.norm(model_dx)
        enc_err = max(np.linalg.norm(r[1] - target) for r in runs.values())
        print(f"  link friction {'on ' if friction else 'off'}: simulated {np.round(dx * 1e3, 3)} mm, |dx| = "
              f"{np.linalg.norm(dx) * 1e3:.3f} mm ({err * 100:+.1f} % off the model); links + payload "
              f"{np.linalg.norm(runs[True][0] - runs[True][1]) * 1e3:.3f} mm; encoder tip to target "
              f"{enc_err * 1e3:.4f} mm after {seconds:g} s")

    print("ringing after a stop from full speed at home (true tip about the encoder tip):")
    for joint in (2, 4, 6):
        f, decay, amp, modes, locked = elastic_ring(config, joint, gains(False))
        nearest = modes[np.argmin(np.abs(modes - f))]
        print(f"  J{joint}: {f:.2f} Hz, decay {decay:.2f} 1/s, peak {amp * 1e3:.3f} mm; nearest locked mode "
              f"{nearest:.2f} Hz ({(f / nearest - 1) * 100:+.1f} %), J{joint}'s own sqrt(K/J) {locked[joint]:.2f} Hz; "
              f"modes {np.round(modes, 1)} Hz")

    errors = [compensated_error(config, payload, friction, seconds / 2, gains(payload)) * 1e3
              for friction in (False, True) for payload in (False, True)]
    print(f"elasticity compensation at the stretched arm, true tip to goal: {errors[0]:.4f} / {errors[1]:.4f} mm "
          f"(no link friction; without / with payload), {errors[2]:.4f} / {errors[3]:.4f} mm (with link friction)")

    true_spread, enc_spread, enc_target = repeatability(config, 10 if args.quick else 20, gains(False))
    print(f"repeatability at home ({10 if args.quick else 20} approaches from random joint offsets of +-8 deg): "
          f"true tip spread {true_spread * 1e3:.3f} mm, encoder tip spread {enc_spread * 1e3:.4f} mm, "
          f"encoder to target <= {enc_target * 1e3:.4f} mm")

    cpu, part = step_cost(config, 2000 if args.quick else 10000)
    print(f"prototype loop step: {cpu:.1f} us thread CPU (median); transmission step alone {part:.1f} us")


if __name__ == "__main__":
    main()
