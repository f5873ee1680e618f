"""Driver pieces without ROS: simulation vs model, PID spec, encoders, reference, pacing, safety."""

import numpy as np
import pytest

from dexter_driver.hardware.core import DriverCore
from dexter_driver.hardware.lifecycle import RefusalKind
from dexter_driver.hardware.encoder import Encoders
from dexter_driver.servo.pacing import Pacer
from dexter_driver.hardware.pid import JointPid, PidGains, StandstillBoost
from dexter_driver.hardware.reference import Horizon, validate_horizon
from dexter_driver.hardware.sim import ArmSimulation
from dexter_model.trajectory import SampledTrajectory
from dexter_model.urdf import build_urdf
from dexter_model import RobotModel


@pytest.fixture(scope="module")
def model():
    return RobotModel.from_yaml("dexter")


def test_simulated_frames_equal_model_fk(model):
    sim = ArmSimulation(model, 0.001)
    try:
        rng = np.random.default_rng(11)
        for q in rng.uniform(model.limits.lower, model.limits.upper, size=(20, model.n)):
            sim.reset(q)
            frames = sim.frame_poses()
            expected = model.frames(q)
            # PyBullet reports link poses in single precision.
            np.testing.assert_allclose(frames[:-1, :3, 3], expected[1:, :3, 3], atol=1e-6)
            np.testing.assert_allclose(frames[:-1, :3, :3], expected[1:, :3, :3], atol=1e-6)
            np.testing.assert_allclose(frames[-1], model.fk(q), atol=1e-6)
    finally:
        sim.close()


def test_urdf_carries_the_configured_masses(model):
    import xml.etree.ElementTree as ET

    root = ET.fromstring(build_urdf(model))
    masses = [float(link.find("inertial/mass").get("value")) for link in root.findall("link")]
    assert sum(masses) == pytest.approx(40.0, abs=1e-3)
    payload = ET.fromstring(build_urdf(model, payload=True))
    assert sum(float(l.find("inertial/mass").get("value")) for l in payload.findall("link")) == pytest.approx(42.0, abs=1e-3)
    joints = [j for j in root.findall("joint") if j.get("type") == "revolute"]
    assert [j.get("name") for j in joints] == model.joint_names
    assert float(joints[1].find("limit").get("upper")) == pytest.approx(np.radians(120.0))


def step_response(model, joint, payload=False, seconds=1.0, transmission="cable"):
    """Normalised step of the joint's encoder reading (what the servo closes on and the driver reports)."""
    core = DriverCore(model, payload=payload, transmission=transmission)
    try:
        for _ in range(100):
            core.step()
        start = core.measurement().position[joint]
        target = core.measurement().position.copy()
        target[joint] += np.radians(5.0)
        assert core.hold(target) is None
        trace = []
        for _ in range(int(seconds * core.rate)):
            core.step()
            trace.append(core.measurement().values[0][joint])
        return (np.array(trace) - start) / np.radians(5.0), core.period
    finally:
        core.close()


@pytest.mark.parametrize("transmission", ["cable", "rigid"])
@pytest.mark.parametrize("joint", range(8))
def test_five_degree_step_meets_the_pid_spec(model, joint, transmission):
    y, dt = step_response(model, joint, transmission=transmission)
    outside = np.nonzero(np.abs(y - 1.0) > 0.02)[0]
    settling = (outside[-1] + 1) * dt
    assert settling <= 0.5, f"J{joint} settles in {settling:.3f} s"
    assert y.max() - 1.0 <= 0.05, f"J{joint} overshoots {100 * (y.max() - 1):.1f} %"
    assert abs(y[-1] - 1.0) * 5.0 < 0.005, "steady-state error under gravity above 0.005 deg"


@pytest.mark.parametrize("transmission", ["cable", "rigid"])
@pytest.mark.parametrize("joint", [1, 6])
def test_step_spec_holds_with_payload(model, joint, transmission):
    y, dt = step_response(model, joint, payload=True, transmission=transmission)
    outside = np.nonzero(np.abs(y - 1.0) > 0.02)[0]
    assert (outside[-1] + 1) * dt <= 0.5
    assert y.max() - 1.0 <= 0.05


def test_arm_holds_home_under_gravity(model):
    core = DriverCore(model)
    try:
        worst = 0.0
        for _ in range(2000):
            m = core.step()
            worst = max(worst, float(np.abs(np.degrees(m.position - model.home)).max()))
        assert worst < 0.05
    finally:
        core.close()


def test_encoder_quantises_positions_and_estimates_velocity():
    enc = Encoders([1000], [10.0], period=0.001, velocity_cutoff_hz=20.0)
    step = 2 * np.pi / 10000
    enc.reset(np.array([0.0]))
    q, _ = enc.sample(np.array([0.4 * step]))
    assert q[0] == 0.0
    q, _ = enc.sample(np.array([0.6 * step]))
    assert q[0] == pytest.approx(step)
    for k in range(2, 400):
        q, v = enc.sample(np.array([k * 1.7 * step]))
    assert v[0] == pytest.approx(1.7 * step / 0.001, rel=0.05)


def test_encoder_rejects_bad_parameters():
    with pytest.raises(ValueError, match="must be > 0"):
        Encoders([0], [10.0], 0.001, 100.0)


def test_horizon_interpolates_cubic_hermite():
    times = np.array([0.0, 0.004])
    p = np.array([[0.0], [0.004]])
    v = np.array([[1.0], [1.0]])
    h = Horizon(times, p, v, np.zeros((2, 1)))
    q, qd, _ = h.sample(0.001)
    assert q[0] == pytest.approx(0.001) and qd[0] == pytest.approx(1.0)
    q, qd, _ = h.sample(1.0)
    assert q[0] == pytest.approx(0.004) and qd[0] == 0.0


def test_validation_refuses_out_of_limit_and_non_finite(model):
    lower, upper, effort = model.limits.lower, model.limits.upper, model.limits.effort
    good = model.home.copy()
    zeros = np.zeros(model.n)
    assert validate_horizon(np.zeros(1), good, zeros, zeros, lower, upper, effort) == ""
    bad = good.copy()
    bad[1] = np.radians(130.0)
    reason = validate_horizon(np.zeros(1), bad, zeros, zeros, lower, upper, effort)
    assert "J1 = 130.000 deg" in reason and "[-120.0, 120.0]" in reason
    bad = good.copy()
    bad[4] = np.nan
    assert "non-finite" in validate_horizon(np.zeros(1), bad, zeros, zeros, lower, upper, effort)
    assert "expected 1 samples x 8" in validate_horizon(np.zeros(1), good[:7], zeros, zeros, lower, upper, effort)
    assert "strictly increasing" in validate_horizon(
        np.array([0.0, 0.0]), np.tile(good, 2), np.zeros(16), np.zeros(16), lower, upper, effort)


def test_refused_command_leaves_the_arm_holding(model):
    core = DriverCore(model)
    try:
        for _ in range(10):
            core.step()
        before = core.measurement().position.copy()
        target = before.copy()
        target[2] = np.radians(200.0)
        reason = core.command(core.time, [0.0], target, np.zeros(8), np.zeros(8))
        assert reason.kind is RefusalKind.INVALID and "outside the joint limits" in reason.text
        for _ in range(200):
            core.step()
        assert np.abs(np.degrees(core.measurement().position - before)).max() < 0.01
        assert core.stats.refused_commands == 1
    finally:
        core.close()


def ramp_j0_for_300_steps(core):
    """Command J0 along a 0.3 rad/s ramp from where the arm is (1 s of samples) and run 300 steps of it;
    returns the sample times (s) and positions (rad) commanded."""
    q0 = core.measurement().position.copy()
    times = np.arange(0.0, 1.0, 0.004)
    ramp = np.tile(q0, (times.size, 1))
    ramp[:, 0] += 0.3 * times
    vel = np.zeros_like(ramp)
    vel[:, 0] = 0.3
    core.command(core.time, times, ramp.ravel(), vel.ravel(), np.zeros(ramp.size))
    for _ in range(300):
        core.step()
    return times, ramp


def test_stop_brings_a_moving_arm_to_rest_and_holds(model):
    core = DriverCore(model)
    try:
        ramp_j0_for_300_steps(core)
        core.stop()
        for _ in range(1500):
            core.step()
        assert not core.tracking and not core.watchdog_tripped
        assert abs(core.measurement().velocity[0]) < 1e-3
    finally:
        core.close()


def test_a_time_restart_while_tracking_holds_the_reference_it_was_at_and_time_starts_from_0(model):
    # A command's horizon is timed on the old time line: it gives way to a hold of its reference at that step
    # (as a hold command would), not of the measured position, which lags the reference while the arm moves.
    core = DriverCore(model)
    try:
        times, ramp = ramp_j0_for_300_steps(core)
        t = core.time
        reference = np.interp(t, times, ramp[:, 0])
        assert abs(core.measurement().position[0] - reference) > 1e-4  # the arm lags the moving reference
        core.restart_time()
        assert core.time == 0.0 and core.measurement().stamp_ns == 0 and not core.tracking
        for _ in range(2000):
            core.step()
        assert abs(core.measurement().position[0] - reference) < np.radians(0.01)
        assert abs(core.measurement().velocity[0]) < 1e-3
    finally:
        core.close()


class FakeClock:
    def __init__(self):
        self.now = 0.0
        self.slept = []

    def __call__(self):
        return self.now

    def sleep(self, seconds):
        self.slept.append(seconds)
        self.now += seconds


def test_realtime_pacer_sleeps_until_due_and_bounds_catch_up():
    clock = FakeClock()
    pacer = Pacer(0.001, fast=False, idle_rtf=0.0, max_catch_up_steps=10, clock=clock, sleep=clock.sleep)
    pacer.pace(0)
    pacer.pace(1)
    assert clock.slept and clock.slept[-1] == pytest.approx(0.001)
    clock.now += 0.005  # a 5 ms stall is caught up: no skip
    pacer.pace(2)
    assert pacer.skipped == 0 and pacer.overruns == 1
    clock.now += 0.1  # a 100 ms stall moves the schedule instead
    pacer.pace(3)
    assert pacer.skipped > 0
    slept = len(clock.slept)
    pacer.pace(4)
    assert len(clock.slept) == slept + 1


def test_fast_pacer_caps_idle_real_time_factor_but_not_motions():
    clock = FakeClock()
    pacer = Pacer(0.001, fast=True, idle_rtf=10.0, max_catch_up_steps=10, clock=clock, sleep=clock.sleep)
    for k in range(1000):
        pacer.pace(k)
    assert clock.now == pytest.approx(0.1, rel=0.02)
    before = clock.now
    for k in range(1000, 2000):
        pacer.pace(k, busy=lambda: True)
    assert clock.now == before


def test_fast_pacer_with_zero_rtf_pauses_until_busy():
    clock = FakeClock()
    pacer = Pacer(0.001, fast=True, idle_rtf=0.0, max_catch_up_steps=10, clock=clock, sleep=clock.sleep)
    waits = []

    def wait(timeout):
        waits.append(timeout)
        clock.now += timeout

    calls = iter([False, False, False, True, True])
    pacer.pace(0, busy=lambda: next(calls), wait=wait)
    assert len(waits) == 3


def test_rendered_image_shows_the_arm(model):
    sim = ArmSimulation(model, 0.001)
    try:
        image = sim.render(160, 120).astype(int)
        r, g, b = image[..., 0], image[..., 1], image[..., 2]
        link_coloured = (r > 150) & (g > 80) & (g < 180) & (b < 80)  # the orange links of the URDF
        assert link_coloured.sum() > 50
    finally:
        sim.close()


def test_gravity_compensation_inside_the_driver_holds_home(model):
    core = DriverCore(model, gravity_compensation=True)
    try:
        for _ in range(2000):
            m = core.step()
        assert np.abs(np.degrees(m.position - model.home)).max() < 0.05
    finally:
        core.close()


def test_a_command_stall_shorter_than_the_horizon_is_ridden_through(model):
    """Commands every 4 ms with a 40 ms horizon; one 36 ms gap (a stall) does not trip the watchdog."""
    core = DriverCore(model, command_timeout=0.02)
    try:
        q0 = core.measurement().position.copy()
        offsets = 0.004 * np.arange(10)
        skipped = set(range(10, 19))  # nine controller periods without a command
        for period in range(60):
            t = core.time
            ramp = np.tile(q0, (10, 1))
            ramp[:, 3] += 0.2 * (t + offsets)
            vel = np.zeros_like(ramp)
            vel[:, 3] = 0.2
            if period not in skipped:
                assert core.command(t, offsets, ramp.ravel(), vel.ravel(), np.zeros(ramp.size)) is None
            for _ in range(4):
                core.step()
        assert core.stats.watchdog_trips == 0 and core.tracking
        assert core.measurement().position[3] == pytest.approx(q0[3] + 0.2 * core.time, abs=np.radians(0.1))
    finally:
        core.close()


def test_realtime_pacer_wakes_once_per_group_and_keeps_the_schedule():
    clock = FakeClock()
    pacer = Pacer(0.001, fast=False, idle_rtf=0.0, max_catch_up_steps=10, steps_per_wakeup=4, clock=clock,
                  sleep=clock.sleep)
    for k in range(400):
        pacer.pace(k)
        clock.now += 0.00002  # each step costs 20 us of wall time
    assert len(clock.slept) == 99  # one sleep per group of 4 steps (none before the first)
    # The last group starts at its due time, step 396 = 0.396 s: sim time keeps up with the wall clock.
    assert clock.now == pytest.approx(0.396 + 4 * 0.00002)
    assert pacer.overruns == 0
    assert min(clock.slept) > 0.0035  # every group's first step waits for its due time


def test_pacer_refuses_a_group_of_zero_steps():
    with pytest.raises(ValueError, match="steps_per_wakeup must be >= 1"):
        Pacer(0.001, fast=False, idle_rtf=0.0, max_catch_up_steps=10, steps_per_wakeup=0)


def hermite_reference(times, p, v, e, t):
    """The suite's vectorised Hermite (the planner's and controller's SampledTrajectory), linear on e."""
    if t <= times[0]:
        return p[0], v[0], e[0]
    if t >= times[-1]:
        return p[-1], np.zeros_like(v[-1]), e[-1]
    q, qd, _ = SampledTrajectory(times, p, v).sample(t - times[0])
    k = int(np.searchsorted(times, t, side="right")) - 1
    s = (t - times[k]) / (times[k + 1] - times[k])
    return q, qd, e[k] + s * (e[k + 1] - e[k])


def test_horizon_interpolation_equals_the_sampled_trajectory_on_both_paths():
    rng = np.random.default_rng(11)
    times = np.cumsum(rng.uniform(0.002, 0.01, 6))
    p, v, e = rng.normal(size=(6, 8)), rng.normal(size=(6, 8)), rng.normal(size=(6, 8))
    h = Horizon(times, p, v, e)
    assert h.end_time == times[-1]
    for t in np.concatenate([[times[0] - 1.0, times[-1] + 1.0], times, rng.uniform(times[0], times[-1], 50)]):
        fast = h.sample_lists(float(t))
        for a, b in zip(fast, hermite_reference(times, p, v, e, float(t))):
            np.testing.assert_allclose(a, b, rtol=0, atol=1e-12)
        for a, b in zip(h.sample(float(t)), fast):
            np.testing.assert_array_equal(a, b)


def test_pid_on_lists_matches_the_seed_law_without_saturation():
    gains = PidGains(kp=np.full(2, 100.0), ki=np.full(2, 50.0), kd=np.full(2, 5.0), setpoint_weight=np.ones(2),
                     integral_limit=np.full(2, 1e9), effort_limit=np.full(2, 1e9))
    pid = JointPid(gains, 0.001)
    pid.reset([0.0, 0.0])
    rng = np.random.default_rng(5)
    integral = np.zeros(2)
    for _ in range(200):
        r, y, v, ff = rng.normal(size=(4, 2))
        tau = pid.update(r.tolist(), [0.0, 0.0], y.tolist(), v.tolist(), ff.tolist())
        # b = 1: no setpoint shaping; tau = Kp e + Ki int(e) + Kd (0 - v) + ff, integrated after the output.
        e = r - y
        np.testing.assert_allclose(tau, 100.0 * e + 50.0 * integral - 5.0 * v + ff, rtol=1e-12)
        integral += e * 0.001
    np.testing.assert_allclose(pid.integral, integral, rtol=1e-12)


def test_the_integral_runs_faster_only_while_the_reading_stands_still_outside_the_band():
    gains = PidGains(kp=np.full(2, 100.0), ki=np.full(2, 50.0), kd=np.zeros(2), setpoint_weight=np.ones(2),
                     integral_limit=np.full(2, 1e9), effort_limit=np.full(2, 1e9))
    boost = StandstillBoost(boost=4.0, after_steps=20, band=1e-4)
    pid = JointPid(gains, 0.001, boost)
    pid.reset([0.0, 0.0])
    # J0 stands still 1e-3 rad off its reference; J1 stands still inside the band.
    for k in range(60):
        pid.update([1e-3, 5e-5], [0.0, 0.0], [0.0, 0.0], [0.0, 0.0], [0.0, 0.0])
        # The reading equals the one before from the second step on: boosted from the 21st.
        steps_plain = min(k + 1, 20)
        expected = 1e-3 * 0.001 * (steps_plain + 5.0 * (k + 1 - steps_plain))
        np.testing.assert_allclose(pid.integral[0], expected, rtol=1e-12)
    np.testing.assert_allclose(pid.integral[1], 60 * 5e-5 * 0.001, rtol=1e-12)  # inside the band: not boosted
    # A reading that moves (a count each step) is integrated at the normal rate.
    moving = JointPid(gains, 0.001, boost)
    moving.reset([0.0, 0.0])
    for k in range(60):
        moving.update([1e-3, 1e-3], [0.0, 0.0], [1e-6 * k, 0.0], [0.0, 0.0], [0.0, 0.0])
    assert moving.integral[0] < 60 * 1e-3 * 0.001 < moving.integral[1]
    # After a reset the count starts again.
    pid.reset([0.0, 0.0])
    pid.update([1e-3, 0.0], [0.0, 0.0], [0.0, 0.0], [0.0, 0.0], [0.0, 0.0])
    np.testing.assert_allclose(pid.integral[0], 1e-6, rtol=1e-12)


@pytest.mark.parametrize("section, message", [
    ({"boost": -1.0, "after_s": 0.02, "band_deg": 0.0005}, "boost must be finite and >= 0"),
    ({"boost": 4.0, "after_s": 0.0001, "band_deg": 0.0005}, "at least one control period"),
    ({"boost": 4.0, "after_s": 0.02, "band_deg": float("nan")}, "band_deg must be finite"),
    ({"boost": 4.0, "after_s": 0.02}, "lacks 'band_deg'"),
])
def test_a_bad_standstill_section_is_refused_with_its_range(section, message):
    with pytest.raises(ValueError, match=message):
        StandstillBoost.from_config(section, 0.001)


def test_the_standstill_section_gives_the_boost_and_no_section_none():
    assert StandstillBoost.from_config(None, 0.001).boost == 0.0
    boost = StandstillBoost.from_config({"boost": 4.0, "after_s": 0.02, "band_deg": 0.0005}, 0.001)
    assert (boost.boost, boost.after_steps) == (4.0, 20) and boost.band == pytest.approx(np.radians(0.0005))
