"""The compiled servo kernel gives the same bits as the Python loops it stands for."""

import random

import numpy as np
import pytest

from dexter_driver.hardware import encoder, friction, friction_compensation, pid, servo_kernel, transmission
from dexter_driver.hardware.core import DriverCore
from dexter_model import RobotModel

MODEL = RobotModel.from_yaml("dexter")
N = MODEL.n
COMPONENTS = (encoder, friction, friction_compensation, pid, transmission, servo_kernel)


@pytest.fixture
def python_path(monkeypatch):
    """Call to switch every component to the Python loops (for what is built from then on)."""
    assert servo_kernel.KERNEL is not None, (
        "the servo kernel dexter_driver/hardware/_servo_kernel.c is not built: run make setup (pip install -e .)")

    def switch():
        for module in COMPONENTS:
            monkeypatch.setattr(module, "KERNEL", None)
    return switch


def floats(rng, scale=1.0, n=N):
    return [rng.uniform(-scale, scale) for _ in range(n)]


def bits(values):
    return np.asarray(values, dtype=float).tobytes()


def test_the_default_path_is_the_compiled_one():
    assert servo_kernel.kernel_name() == "c", "build the servo kernel (make setup); DEXTER_SERVO_KERNEL=python?"


@pytest.mark.parametrize("kind", ["apply", "solve", "apply_transpose", "solve_transpose"])
def test_coupling_products_match_the_python_methods(kind):
    coupling = transmission.TransmissionModel.from_config(MODEL.config, 1e-3).coupling
    assert not coupling.identity
    ops = servo_kernel.coupling_ops(coupling, kind)
    rng = random.Random(1)
    for _ in range(200):
        values = floats(rng, 3.0)
        expected = getattr(coupling, kind)(values)
        got = servo_kernel.KERNEL.coupling(ops, values, kind.startswith("apply"))
        assert bits(got) == bits(expected)


def test_encoders_pid_friction_and_transmissions_match_the_python_loops(python_path):
    fast = DriverCore(MODEL, transmission="cable")
    try:
        drive, comp = fast.drive, fast.friction_compensation
        python_path()
        slow = DriverCore(MODEL, transmission="cable")
        try:
            rng = random.Random(2)
            boosted = 0
            for k in range(300):
                q, qd, ref, refv, ff = (floats(rng, 2.0), floats(rng, 1.0), floats(rng, 2.0), floats(rng, 1.0),
                                        floats(rng, 20.0))
                if k % 3 == 0:  # within half a count of 0 (a count of -0.0 in C, 0 in Python) and on the limits
                    q = [v * 1e-9 for v in q]
                    ff = [v * 100.0 for v in ff]
                if (k // 40) % 2:  # a reading that stays: the PID's integral boost at standstill
                    q = held
                held = q
                for core in (fast, slow):
                    core.result = (core.encoders.read(q), core.pid.update(ref, refv, q, qd, ff),
                                   core.friction_compensation.added_to(ff, ref, q, core._effort_limit),
                                   core.drive.step(ff, q, qd), core.drive.phi, core.drive.omega,
                                   core.drive.cable_torque, core.drive.motor_torque, core.drive.friction.torque,
                                   core.pid.integral.tolist())
                for got, expected in zip(fast.result, slow.result):
                    assert bits(got) == bits(expected)
                boosted += min(fast.pid._still) >= fast.pid.standstill.after_steps
            assert boosted > 50 and fast.pid.standstill.boost > 0, "the standstill boost ran"
            assert drive is fast.drive and comp is fast.friction_compensation
        finally:
            slow.close()
    finally:
        fast.close()


@pytest.mark.parametrize("transmission_kind", ["cable", "rigid"])
def test_a_closed_loop_motion_gives_the_same_bits_on_both_paths(python_path, transmission_kind):
    def run():
        core = DriverCore(MODEL, transmission=transmission_kind)
        try:
            q0 = core.measurement().position.copy()
            goal = q0 + np.radians(np.linspace(-20.0, 20.0, N))
            trace = []
            for k in range(1500):
                if k % 4 == 0:
                    s = min(1.0, k / 1000.0)
                    blend = 3 * s ** 2 - 2 * s ** 3
                    q = q0 + blend * (goal - q0)
                    offsets = 0.004 * np.arange(10)
                    core.command(core.time, offsets, np.tile(q, (10, 1)).ravel(), np.zeros(10 * N), np.zeros(10 * N),
                                 motion_id=1)
                m = core.step()
                trace.append(bits(m.position) + bits(m.velocity) + bits(m.effort) + bits(m.truth[0]))
            return trace
        finally:
            core.close()

    compiled = run()
    python_path()
    assert run() == compiled
