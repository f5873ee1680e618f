"""Unit tests of dexter_planner.cartesian (pure numpy + scipy, no ROS)."""

import math

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from dexter_planner.cartesian import CartesianLine, CartesianSample, axis_angle_matrix
from dexter_planner.timing import QUINTIC_PEAK_ACCELERATION, QUINTIC_PEAK_VELOCITY

LIMIT_TOL = 1e-9


def random_line(seed, **kw):
    rng = np.random.default_rng(seed)
    p0 = rng.uniform(-0.6, 0.6, 3)
    p1 = p0 + rng.uniform(-0.5, 0.5, 3)
    R0 = Rotation.random(random_state=rng).as_matrix()
    R1 = Rotation.random(random_state=rng).as_matrix()
    args = dict(vmax_lin=0.2, vmax_ang=1.0)
    args.update(kw)
    return CartesianLine(p0, R0, p1, R1, **args)


def skew_to_vec(m):
    return np.array([m[2, 1] - m[1, 2], m[0, 2] - m[2, 0], m[1, 0] - m[0, 1]]) / 2


@pytest.mark.parametrize("seed", range(20))
def test_line_geometry_and_limits(seed):
    line = random_line(seed, amax_lin=0.5, amax_ang=2.0)
    ts = np.linspace(-0.1, line.duration + 0.1, 4001)
    smp = line.sample_many(ts)
    # position stays on the segment: p = p0 + s (p1 - p0), 0 <= s <= 1
    u = line.delta / line.length
    rel = smp.p - line.p0
    off_line = rel - np.outer(rel @ u, u)
    assert np.max(np.linalg.norm(off_line, axis=1)) < 1e-12
    along = rel @ u
    assert np.all(along >= -1e-12) and np.all(along <= line.length + 1e-12)
    np.testing.assert_allclose(along, smp.s * line.length, atol=1e-12)
    # orientation: R0^T R(t) is a rotation of s * theta about the fixed axis
    rel_rot = np.einsum("ji,mjk->mik", line.R0, smp.R)
    rv = Rotation.from_matrix(rel_rot).as_rotvec()
    np.testing.assert_allclose(rv, np.outer(smp.s * line.angle, line.axis), atol=1e-9)
    # R stays orthonormal
    err = np.einsum("mji,mjk->mik", smp.R, smp.R) - np.eye(3)
    assert np.max(np.abs(err)) < 1e-12
    # end conditions: poses and rest
    start, end = line.sample(0.0), line.sample(line.duration)
    np.testing.assert_allclose(start.p, line.p0, atol=1e-15)
    np.testing.assert_allclose(start.R, line.R0, atol=1e-15)
    np.testing.assert_allclose(end.p, line.p1, atol=1e-12)
    np.testing.assert_allclose(end.R, line.R1, atol=1e-12)
    for smp_end in (start, end):
        assert smp_end.sd == 0.0 and smp_end.sdd == 0.0
        np.testing.assert_array_equal(smp_end.v, 0.0)
        np.testing.assert_array_equal(smp_end.w, 0.0)
    # peaks within limits, and one limit is active (minimum time)
    speed = np.max(np.linalg.norm(smp.v, axis=1))
    rate = np.max(np.linalg.norm(smp.w, axis=1))
    acc = np.max(np.abs(smp.sdd)) * line.length
    ang_acc = np.max(np.abs(smp.sdd)) * line.angle
    ratios = [speed / 0.2, rate / 1.0, acc / 0.5, ang_acc / 2.0]
    assert max(ratios) <= 1 + LIMIT_TOL
    assert max(ratios) == pytest.approx(1.0, rel=1e-6)


def test_duration_formula_hand_worked():
    # L = 0.3 m at 0.2 m/s: 15/8 * 0.3 / 0.2 = 2.8125 s; 90 deg at 1 rad/s:
    # 15/8 * pi/2 = 2.945 s -> the rotation sets T.
    R1 = Rotation.from_euler("z", 90, degrees=True).as_matrix()
    line = CartesianLine([0, 0, 0], np.eye(3), [0.3, 0, 0], R1, 0.2, 1.0)
    assert line.duration == pytest.approx(15 / 8 * math.pi / 2)
    assert line.length == pytest.approx(0.3) and line.angle == pytest.approx(math.pi / 2)
    np.testing.assert_allclose(line.axis, [0, 0, 1], atol=1e-15)
    # with amax_lin = 0.01 m/s^2: sqrt(10/sqrt(3) * 0.3 / 0.01) = 13.16 s
    slow = CartesianLine([0, 0, 0], np.eye(3), [0.3, 0, 0], R1, 0.2, 1.0, amax_lin=0.01)
    assert slow.duration == pytest.approx(math.sqrt(QUINTIC_PEAK_ACCELERATION * 30))
    longer = CartesianLine([0, 0, 0], np.eye(3), [0.3, 0, 0], R1, 0.2, 1.0, duration=10.0)
    assert longer.duration == 10.0
    mid = longer.sample(5.0)
    assert mid.s == pytest.approx(0.5)
    assert np.linalg.norm(mid.v) == pytest.approx(QUINTIC_PEAK_VELOCITY * 0.3 / 10)


def test_angular_velocity_is_derivative_of_R():
    line = random_line(3)
    eps = 1e-6
    for t in np.linspace(0.05, 0.95, 7) * line.duration:
        Rp, Rm = line.sample(t + eps).R, line.sample(t - eps).R
        smp = line.sample(t)
        w_num = skew_to_vec((Rp - Rm) / (2 * eps) @ smp.R.T)
        np.testing.assert_allclose(w_num, smp.w, atol=1e-7)
        v_num = (line.sample(t + eps).p - line.sample(t - eps).p) / (2 * eps)
        np.testing.assert_allclose(v_num, smp.v, atol=1e-9)
        sd_num = (line.sample(t + eps).s - line.sample(t - eps).s) / (2 * eps)
        assert sd_num == pytest.approx(smp.sd, abs=1e-8)


def test_zero_rotation_pure_translation():
    R = Rotation.from_euler("zyz", [10, 20, 30], degrees=True).as_matrix()
    line = CartesianLine([0, 0, 0], R, [0.1, 0.2, 0.0], R, 0.2, 1.0)
    assert line.angle == 0.0
    assert np.all(np.isfinite(line.axis)) and np.linalg.norm(line.axis) == pytest.approx(1)
    smp = line.sample_many(np.linspace(0, line.duration, 101))
    assert np.all(np.isfinite(smp.R)) and np.all(np.isfinite(smp.w))
    np.testing.assert_allclose(smp.R, np.broadcast_to(R, smp.R.shape), atol=1e-15)
    np.testing.assert_array_equal(smp.w, 0.0)
    assert line.duration == pytest.approx(15 / 8 * math.sqrt(0.05) / 0.2)


def test_zero_motion():
    line = CartesianLine([0.1, 0, 0], np.eye(3), [0.1, 0, 0], np.eye(3), 0.2, 1.0)
    assert line.duration == 0.0 and line.length == 0.0 and line.angle == 0.0
    for t in (-1.0, 0.0, 1.0):
        smp = line.sample(t)
        assert np.all(np.isfinite(smp.p)) and np.all(np.isfinite(smp.R))
        np.testing.assert_array_equal(smp.v, 0.0)


def test_pure_rotation():
    R1 = Rotation.from_rotvec([0.3, -0.2, 0.9]).as_matrix()
    line = CartesianLine([0, 0, 0.5], np.eye(3), [0, 0, 0.5], R1, 0.2, 0.5)
    assert line.length == 0.0
    smp = line.sample_many(np.linspace(0, line.duration, 51))
    np.testing.assert_array_equal(smp.v, 0.0)
    assert np.all(np.isfinite(smp.p))
    np.testing.assert_allclose(line.angle * line.axis, [0.3, -0.2, 0.9], atol=1e-12)


@pytest.mark.parametrize("angle", [math.pi - 1e-3, math.pi - 1e-9, math.pi])
def test_rotation_near_pi(angle):
    axis = np.array([1.0, -2.0, 0.5]) / np.linalg.norm([1.0, -2.0, 0.5])
    R0 = Rotation.from_euler("xyz", [0.4, -0.3, 1.1]).as_matrix()
    R1 = R0 @ axis_angle_matrix(axis, angle)
    line = CartesianLine([0, 0, 0], R0, [0, 0, 0], R1, 0.2, 1.0)
    assert line.angle == pytest.approx(angle, abs=1e-9)
    # at exactly pi the axis sign is arbitrary; near it it must be accurate
    sign = np.sign(line.axis @ axis)
    np.testing.assert_allclose(sign * line.axis, axis, atol=1e-7)
    if angle < math.pi:
        assert sign == 1.0
    end = line.sample(line.duration)
    np.testing.assert_allclose(end.R, R1, atol=1e-12)
    mid = line.sample(line.duration / 2)
    np.testing.assert_allclose(mid.R, R0 @ axis_angle_matrix(sign * axis, angle / 2),
                               atol=1e-7)
    assert np.max(np.linalg.norm(line.sample_many(
        np.linspace(0, line.duration, 501)).w, axis=1)) <= 1.0 * (1 + LIMIT_TOL)


def test_lerp_channel():
    line = random_line(7)
    e0, e1 = math.radians(-30.0), math.radians(45.0)
    smp = line.sample(0.3 * line.duration)
    e, ed, edd = smp.lerp(e0, e1)
    assert e == pytest.approx(e0 + smp.s * (e1 - e0))
    assert ed == pytest.approx(smp.sd * (e1 - e0))
    assert edd == pytest.approx(smp.sdd * (e1 - e0))
    # the same law as the position: channel progress equals path progress
    p = line.p0 + smp.s * line.delta
    np.testing.assert_allclose(p, smp.p, atol=1e-15)
    many = line.sample_many(np.linspace(0, line.duration, 11))
    e, ed, _ = many.lerp(e0, e1)
    assert e.shape == (11,) and e[0] == e0 and e[-1] == pytest.approx(e1)
    vec, _, _ = many.lerp([0.0, 1.0], [1.0, 3.0])
    assert vec.shape == (11, 2)
    np.testing.assert_allclose(vec[-1], [1.0, 3.0])
    assert isinstance(smp, CartesianSample)


def test_clamping_matches_ends():
    line = random_line(11)
    before, after = line.sample(-5.0), line.sample(line.duration + 5.0)
    np.testing.assert_allclose(before.p, line.p0, atol=1e-15)
    np.testing.assert_allclose(after.p, line.p1, atol=1e-12)
    np.testing.assert_allclose(after.R, line.R1, atol=1e-12)
    assert before.s == 0.0 and after.s == 1.0 and after.sd == 0.0


I3 = np.eye(3)


@pytest.mark.parametrize("build, message", [
    (lambda: CartesianLine([0, 0, np.nan], I3, [0, 0, 0], I3, 0.2, 1), r"p0 must be finite"),
    (lambda: CartesianLine([0, 0], I3, [0, 0, 0], I3, 0.2, 1), r"p0 must have shape \(3,\)"),
    (lambda: CartesianLine([0, 0, 0], 2 * I3, [0, 0, 0], I3, 0.2, 1), r"R0 is not a rotation"),
    (lambda: CartesianLine([0, 0, 0], I3, [0, 0, 0], -I3, 0.2, 1), r"R1 is not a rotation"),
    (lambda: CartesianLine([0, 0, 0], I3[:2], [0, 0, 0], I3, 0.2, 1), r"R0 must have shape"),
    (lambda: CartesianLine([0, 0, 0], I3, [1, 0, 0], I3, 0.0, 1),
     r"vmax_lin must be finite and > 0"),
    (lambda: CartesianLine([0, 0, 0], I3, [1, 0, 0], I3, 0.2, np.inf), r"vmax_ang must be"),
    (lambda: CartesianLine([0, 0, 0], I3, [1, 0, 0], I3, 0.2, 1, amax_lin=-1), r"amax_lin must"),
    (lambda: CartesianLine([0, 0, 0], I3, [1, 0, 0], I3, 0.2, 1, duration=1.0),
     r"shorter than the minimum 9\.375"),
    (lambda: CartesianLine([0, 0, 0], I3, [1, 0, 0], I3, 0.2, 1).sample(np.nan), r"finite"),
])
def test_bad_input_messages(build, message):
    with pytest.raises(ValueError, match=message):
        build()
