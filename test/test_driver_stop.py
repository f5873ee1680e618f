"""Controlled stops of the servo core: lost commands and the stop service brake along the path, then hold."""

import numpy as np
import pytest

from dexter_driver.hardware.core import DriverCore
from dexter_driver.hardware.lifecycle import RefusalKind
from dexter_driver.hardware.reference import ramp_profile, stop_duration, stop_ramp
from dexter_model import RobotModel
from dexter_model.kernel import FusedKernel

PERIOD = 0.004  # controller period, s


# Largest move back toward where the arm was when its commands stopped, m (the 0.1 mm). The
# rigid arm's comes only from the servo's lag. The cable arm's motors are pulled back by the links'
# swing on the cables: 0.24 mm at the tip from half speed when the deceleration ended at once, 0.08 mm
# with the stop's taper (see test_a_stop_tapered_over_the_cable_period_leaves_less_ringing).
REBOUND = {"rigid": 1e-4, "cable": 1e-4}


@pytest.fixture(scope="module")
def model():
    return RobotModel.from_yaml("dexter")


@pytest.fixture(params=["cable", "rigid"])
def transmission(request):
    return request.param


def joint_velocity(model):
    """A joint motion at half of every joint's speed limit, signs mixed."""
    return 0.5 * model.limits.velocity * np.array([1, -1, 1, 1, -1, 1, -1, 1])


def speed_up(t, ramp_time=0.5):
    """Fraction of the cruise displacement and of the cruise speed at ``t``: a smooth start from rest
    (smoothstep speed over ``ramp_time``, as the planner's profiles start), then cruise."""
    x = np.clip(t / ramp_time, 0.0, 1.0)
    displacement = np.where(t < ramp_time, ramp_time * (x ** 3 - 0.5 * x ** 4), 0.5 * ramp_time + (t - ramp_time))
    return displacement, 3 * x ** 2 - 2 * x ** 3


def run_commands(core, q0, v, periods, offsets=PERIOD * np.arange(10)):
    """Command a joint line from q0 towards velocity ``v`` (smooth start, then cruise), with gravity
    feed-forward as the controller's pd_gravity mode, for ``periods`` controller periods (4 steps each)."""
    for _ in range(periods):
        t = core.time
        displacement, speed = speed_up(t + offsets)
        ref = q0 + v * displacement[:, None]
        vel = v * speed[:, None]
        effort = np.array([core.sim.gravity_torque(q) for q in ref])
        assert core.command(t, offsets, ref.ravel(), vel.ravel(), effort.ravel(), motion_id=7) is None
        for _ in range(4):
            core.step()


def tip_path(model, core, steps):
    kernel = FusedKernel(model)
    path = []
    for _ in range(steps):
        m = core.step()
        path.append(kernel.fk(m.values[0])[:3, 3])
    return np.array(path)


@pytest.mark.parametrize("brake_after", [None, PERIOD + 0.0005])
def test_lost_commands_brake_along_the_path_without_rebound_then_hold(model, brake_after, transmission):
    core = DriverCore(model, brake_after=brake_after, transmission=transmission)
    kernel = FusedKernel(model)
    try:
        q0 = core.measurement().position.copy()
        v = joint_velocity(model)
        run_commands(core, q0, v, 200)
        last_stamp = core.time - PERIOD
        kill_tip = kernel.fk(core.measurement().position)[:3, 3]
        path = tip_path(model, core, 1500)
        assert core.watchdog_tripped and core.stats.watchdog_trips == 1 and core.braking
        # Travel: the reference runs on at speed until it brakes (at the end of the horizon, or
        # brake_after past the newest command), then the ramp's own stopping distance.
        braking_from = last_stamp + (0.036 if brake_after is None else brake_after)
        q_brake = q0 + v * speed_up(braking_from)[0]
        ramp = stop_ramp(0.0, q_brake, v, np.zeros(8), model.limits.acceleration, model.limits.lower,
                         model.limits.upper, PERIOD, taper=core.stop_taper)
        coast = [q0 + v * speed_up(t)[0] for t in np.linspace(last_stamp, braking_from, 50)]
        braked = [ramp.sample(t)[0] for t in np.linspace(0.0, ramp.end_time, 200)]
        reference_tips = np.array([kernel.fk(q)[:3, 3] for q in coast + braked])
        allowed = np.linalg.norm(np.diff(reference_tips, axis=0), axis=1).sum() + 1e-3
        travel = np.linalg.norm(np.diff(np.vstack([kill_tip, path]), axis=0), axis=1).sum()
        assert travel <= allowed
        # Never back toward where it was when the commands stopped, beyond the rebound of the transmission.
        distance_from_kill = np.linalg.norm(path - kill_tip, axis=1)
        assert np.max(np.maximum.accumulate(distance_from_kill) - distance_from_kill) <= REBOUND[transmission]
        # It holds where it stopped: drift <= 0.01 mm over 10 s.
        drift = tip_path(model, core, 10000)
        assert np.linalg.norm(drift - drift[0], axis=1).max() <= 1e-5
    finally:
        core.close()


def test_commands_of_a_tripped_motion_are_refused_and_a_new_motion_runs(model, transmission):
    core = DriverCore(model, brake_after=PERIOD + 0.0005, transmission=transmission)
    try:
        q0 = core.measurement().position.copy()
        v = 0.2 * model.limits.velocity
        run_commands(core, q0, v, 10)
        for _ in range(200):
            core.step()
        assert core.watchdog_tripped
        offsets = PERIOD * np.arange(10)
        stale = np.tile(core.measurement().position, (10, 1))
        reason = core.command(core.time, offsets, stale.ravel(), np.zeros(80), np.zeros(80), motion_id=7)
        assert reason.kind is RefusalKind.TRIPPED and "after its watchdog tripped" in reason.text
        assert core.command(core.time, offsets, stale.ravel(), np.zeros(80), np.zeros(80), motion_id=8) is None
        core.step()
        assert core.tracking and not core.braking
    finally:
        core.close()


def test_a_late_command_takes_over_from_the_braking_reference(model, transmission):
    """A stall shorter than the horizon only slows the reference a little: tracking resumes, no trip."""
    v = 0.5 * model.limits.velocity
    finals = []
    for stall in (False, True):
        core = DriverCore(model, brake_after=PERIOD + 0.0005, transmission=transmission)
        try:
            q0 = core.measurement().position.copy()
            run_commands(core, q0, v, 100)
            if stall:
                for _ in range(16):  # 16 ms without a command: the core brakes
                    core.step()
                assert core.braking and not core.watchdog_tripped
                run_commands(core, q0, v, 96)
            else:
                run_commands(core, q0, v, 100)
            assert not core.braking and core.stats.watchdog_trips == 0
            finals.append(core.measurement().position.copy())
        finally:
            core.close()
    assert np.abs(np.degrees(finals[1] - finals[0])).max() < 0.05


@pytest.mark.parametrize("late", [0.0, 0.05, 0.19])
def test_a_command_applied_after_its_brake_time_stops_where_it_was_due_to(model, transmission, late):
    """A command that reaches the core ``late`` s after its stamp (a slow network, an idle fast-mode
    driver running ahead of its client) stops from its reference at its brake time, not from where
    the reference would have run on to since: the arm never goes beyond that plus the braking distance."""
    brake_after = PERIOD + 0.0005
    core = DriverCore(model, brake_after=brake_after, transmission=transmission)
    try:
        for _ in range(50):
            core.step()
        start = core.measurement().position.copy()
        times = PERIOD * np.arange(10)
        ramp = np.tile(start, (times.size, 1))
        ramp[:, 0] += 0.4 * times
        velocity = np.zeros_like(ramp)
        velocity[:, 0] = 0.4
        assert core.command(core.time - late, times, ramp.ravel(), velocity.ravel(), np.zeros(ramp.size)) is None
        for _ in range(1500):
            core.step()
        assert core.watchdog_tripped and not core.tracking
        stop_time = 0.4 / model.limits.acceleration[0]
        braking = 0.4 * ramp_profile([stop_duration(stop_time, core.stop_taper)], stop_time, core.stop_taper)[1][0]
        held = core.measurement().position[0] - start[0]
        # Brake due at brake_after, applied at most one millisecond step after it.
        assert 0.4 * brake_after + braking - np.radians(0.02) < held < 0.4 * (brake_after + 0.001) + braking \
            + np.radians(0.02)
    finally:
        core.close()


def test_stop_ramp_is_synchronised_along_the_velocity_direction(model):
    q = model.home.copy()
    v = np.array([0.3, -0.2, 0.1, 0.0, 0.4, -0.4, 0.5, 0.1])
    a = model.limits.acceleration
    h = stop_ramp(1.0, q, v, np.zeros(8), a, model.limits.lower, model.limits.upper, 0.004)
    assert h.hold_after
    np.testing.assert_allclose(h.velocity[-1], 0.0, atol=1e-12)
    np.testing.assert_allclose(h.position[0], q)
    dv = np.abs(np.diff(h.velocity, axis=0)) / 0.004
    assert np.all(dv <= a + 1e-9)
    # Every sample lies on the line q + s v: the arm stops along the direction it moved in.
    s = (h.position - q) @ v / (v @ v)
    np.testing.assert_allclose(h.position, q + s[:, None] * v, atol=1e-12)
    stop_time = np.max(np.abs(v) / a)
    assert h.end_time - 1.0 == pytest.approx(np.ceil(stop_time / 0.004) * 0.004, abs=1e-9)


def test_stop_ramp_taper_fades_the_deceleration_out_within_the_limits(model):
    q = model.home.copy()
    v = np.array([0.3, -0.2, 0.1, 0.0, 0.4, -0.4, 0.5, 0.1])
    a = model.limits.acceleration
    stop_time = np.max(np.abs(v) / a)
    for taper in (0.1, 4.0 * stop_time):  # a fade shorter than the stop, and one longer
        h = stop_ramp(1.0, q, v, np.zeros(8), a, model.limits.lower, model.limits.upper, 0.001, taper=taper)
        np.testing.assert_allclose(h.velocity[-1], 0.0, atol=1e-12)
        assert h.end_time - 1.0 == pytest.approx(stop_duration(stop_time, taper), abs=0.001)
        decel = -np.diff(h.velocity, axis=0) / 0.001 * np.sign(v)
        assert np.all(decel >= -1e-9) and np.all(np.abs(decel) <= a + 1e-6)  # slows down only, within the limits
        # The last part of the deceleration is a linear fade to zero: no step of acceleration at the end.
        assert np.abs(decel[-1]).max() < 0.02 * a.max()
        s = (h.position - q) @ v / (v @ v)
        np.testing.assert_allclose(h.position, q + s[:, None] * v, atol=1e-12)
        # Its extra distance over the untapered ramp is taper^2 / (24 T) of the start velocity (T >= taper / 2).
        plain = stop_ramp(1.0, q, v, np.zeros(8), a, model.limits.lower, model.limits.upper, 0.001)
        extra = (s[-1] - (plain.position[-1] - q) @ v / (v @ v))
        if stop_time >= taper / 2:
            assert extra == pytest.approx(taper ** 2 / (24 * stop_time), rel=1e-6)
        else:
            assert extra > 0.0
    # No taper: exactly the constant deceleration (the rigid arm's stop, unchanged).
    plain = stop_ramp(1.0, q, v, np.zeros(8), a, model.limits.lower, model.limits.upper, 0.004)
    tau = np.minimum(np.arange(0.0, stop_time + 0.004, 0.004), stop_time)[:, None]
    np.testing.assert_array_equal(plain.position, np.clip(q + v * (tau - 0.5 * tau * tau / stop_time),
                                                          model.limits.lower, model.limits.upper))


def test_a_stop_tapered_over_the_cable_period_leaves_less_ringing(model):
    """The cable arm's stop, its deceleration faded over one period of the lowest coupled mode, leaves the
    true tip (ground truth) ringing far less than a stop ending at full deceleration."""
    rings = {}
    for taper in (0.0, None):
        core = DriverCore(model, brake_after=PERIOD + 0.0005)
        if taper is not None:
            core.stop_taper = taper
        kernel = FusedKernel(model)
        try:
            q0 = core.measurement().position.copy()
            run_commands(core, q0, joint_velocity(model), 200)
            kill_tip = kernel.fk(core.measurement().position)[:3, 3]
            true = []
            for _ in range(1500):
                core.step()
                true.append(kernel.fk(core.measurement().truth[0])[:3, 3])
            d = np.linalg.norm(np.array(true) - kill_tip, axis=1)
            rings[taper] = float(np.max(np.maximum.accumulate(d) - d))
        finally:
            core.close()
    assert core.stop_taper > 0.0
    assert rings[None] < 0.5 * rings[0.0], rings
