"""Cartesian lines where the IK jumps between samples: bisection refinement, slowed passages, named refusals."""

import dataclasses
import math

import numpy as np
import pytest

from dexter_model import RobotModel
from dexter_planner.ik import IKSolver
from dexter_planner.path import PathFault, SelfMotion
from dexter_planner.planning import PlannerSettings, plan_cartesian_move
from dexter_planner.timing import path_parameter_at, path_time_law

MODEL = RobotModel.from_yaml("dexter")
SETTINGS = PlannerSettings.from_config(MODEL.config)
# What the planner did before the refinement (and the sweeps): any step above the limit between samples
# refused the line.
NO_BISECTION = dataclasses.replace(SETTINGS, max_bisections=0, self_motion_sweep_deg=0.0)
# What it did before the self-motion sweeps: the first pass's fault refused the line.
NO_SWEEP = dataclasses.replace(SETTINGS, self_motion_sweep_deg=0.0)


@pytest.fixture(scope="module")
def ik():
    return IKSolver(MODEL)


def plan(ik, q_deg, goal_deg, settings=SETTINGS):
    q, goal = np.radians(q_deg), np.radians(goal_deg)
    return plan_cartesian_move(MODEL, ik, q, MODEL.fk(goal), MODEL.elbow_angle(goal), 1.0, settings=settings)


def line_deviation_mm(plan_, T0, T1):
    a, b = T0[:3, 3], T1[:3, 3]
    u = (b - a) / np.linalg.norm(b - a)
    d = np.array([MODEL.fk(q)[:3, 3] for q in plan_.positions]) - a
    return 1000.0 * float(np.linalg.norm(d - np.outer(d @ u, u), axis=1).max())


def test_fast_passage_is_refined_and_slowed_within_the_limits(ik):
    # 120 mm along this line J3 runs into its limit and the other joints take over within a fraction of a
    # millimetre: 8400 deg per unit of s on the refined samples, continuous (each refined step below 3 deg).
    q_deg = [90.21, -0.62, 7.03, 68.59, -20.48, 56.28, 50.67, 103.69]
    goal_deg = [44.0, 26.86, 58.33, 102.0, -78.72, 99.91, 102.0, 102.0]
    before = plan(ik, q_deg, goal_deg, NO_BISECTION)
    assert not before.success
    after = plan(ik, q_deg, goal_deg)
    assert after.success, after.reason
    assert "IK samples inserted where the joints turn fast" in after.summary
    vmax, amax = MODEL.limits.velocity, MODEL.limits.acceleration
    assert np.all(np.abs(after.velocities) <= vmax * (1 + 1e-6))
    assert np.all(np.abs(after.accelerations) <= amax * (1 + 1e-6))
    assert np.all(np.diff(after.times) > 0)
    # the published samples are continuous: no joint moves more than its speed limit allows in one interval
    steps = np.abs(np.diff(after.positions, axis=0)) / np.diff(after.times)[:, None]
    assert np.all(steps <= vmax * 1.05)
    T0, T1 = MODEL.fk(np.radians(q_deg)), MODEL.fk(np.radians(goal_deg))
    assert line_deviation_mm(after, T0, T1) <= 0.05
    T_end = MODEL.fk(after.positions[-1])
    assert 1000.0 * np.linalg.norm(T_end[:3, 3] - T1[:3, 3]) <= SETTINGS.final_position_tolerance_mm


def test_joint_limit_on_the_path_is_refused_naming_it(ik):
    # J7 reaches -120 deg 148 mm along the line; beyond it the pose needs J7 further out (the other joints
    # cannot turn the tool without it there: the task Jacobian without J7 is singular), and the IK lands on
    # another wrist configuration 200 deg away.
    p = plan(ik, [147.41, 59.7, 24.92, 99.75, -58.08, -69.32, 22.96, -93.04],
             [91.69, 61.49, 20.87, 102.0, -42.57, -67.62, 22.58, -102.0])
    assert not p.success
    assert p.path_fault is PathFault.JOINT_LIMIT
    assert p.reason.startswith("joint limit reached at s = 0.15")
    assert "J7 at its limit -120.0 deg" in p.reason and "mm along the line" in p.reason


SINGULAR_CROSSING = ([105.32, -91.66, -32.91, -37.13, -79.01, 25.83, 60.68, -38.0],
                     [148.75, -56.0, -77.42, -5.1, -33.09, -10.5, 69.52, -21.35])
# J5 reaches +120 deg 150 mm along the line while the redundant joints stay where the warm starts keep them.
LIMIT_BY_BRANCH = ([-69.14, 77.59, 2.0, 70.82, 28.5, 49.32, -83.33, 8.39],
                   [-68.21, 102.0, -14.65, 82.6, -24.39, 35.84, -102.0, -33.58])


def test_singular_crossing_is_refused_with_its_figures(ik):
    # Without the sweeps: the shoulder-wrist line passes the vertical, where the elbow angle has no
    # reference, and the requested elbow angle cannot be followed continuously on the first pass's branch.
    p = plan(ik, *SINGULAR_CROSSING, settings=NO_SWEEP)
    assert not p.success
    assert p.path_fault is PathFault.SINGULAR
    assert p.reason.startswith("singular crossing at s = 0.73")
    assert "smallest singular value of the pose + elbow Jacobian" in p.reason
    tilt = float(p.reason.split("that line ")[1].split(" deg from vertical")[0])
    assert tilt < 0.01


def check_on_the_line_inside_the_limits(p, q_deg, goal_deg):
    """Every sample inside the joint limits and within the speed/acceleration limits, FK on the line, goal met."""
    lower, upper = MODEL.limits.lower, MODEL.limits.upper
    assert np.all(p.positions >= lower) and np.all(p.positions <= upper)
    assert np.all(np.abs(p.velocities) <= MODEL.limits.velocity * (1 + 1e-6))
    assert np.all(np.abs(p.accelerations) <= MODEL.limits.acceleration * (1 + 1e-6))
    # continuous: no sample-to-sample change beyond what the speed limit allows
    steps = np.abs(np.diff(p.positions, axis=0)) / np.diff(p.times)[:, None]
    assert np.all(steps <= MODEL.limits.velocity * 1.05)
    T0, T1 = MODEL.fk(np.radians(q_deg)), MODEL.fk(np.radians(goal_deg))
    assert line_deviation_mm(p, T0, T1) <= 0.05
    T_end = MODEL.fk(p.positions[-1])
    assert 1000.0 * np.linalg.norm(T_end[:3, 3] - T1[:3, 3]) <= SETTINGS.final_position_tolerance_mm
    elbow_goal = MODEL.elbow_angle(np.radians(goal_deg))
    assert abs(math.degrees(MODEL.elbow_angle(p.positions[-1]) - elbow_goal)) <= SETTINGS.final_elbow_tolerance_deg


def test_limit_reached_on_one_branch_is_passed_by_sweeping_the_self_motion(ik):
    before = plan(ik, *LIMIT_BY_BRANCH, settings=NO_SWEEP)
    assert not before.success and before.path_fault is PathFault.JOINT_LIMIT
    assert "J5 at its limit 120.0 deg" in before.reason
    after = plan(ik, *LIMIT_BY_BRANCH)
    assert after.success, after.reason
    assert "swept along the self-motion" in after.summary
    check_on_the_line_inside_the_limits(after, *LIMIT_BY_BRANCH)
    # J5 came close to its limit and stayed inside it
    assert math.degrees(after.positions[:, 5].max()) > 100.0


def test_singular_crossing_is_passed_by_sweeping_the_self_motion(ik):
    p = plan(ik, *SINGULAR_CROSSING)
    assert p.success, p.reason
    assert "swept along the self-motion" in p.summary
    check_on_the_line_inside_the_limits(p, *SINGULAR_CROSSING)


def test_a_limit_that_no_sweep_passes_is_refused_naming_both(ik):
    p = plan(ik, [147.41, 59.7, 24.92, 99.75, -58.08, -69.32, 22.96, -93.04],
             [91.69, 61.49, 20.87, 102.0, -42.57, -67.62, 22.58, -102.0])
    assert not p.success and p.path_fault is PathFault.JOINT_LIMIT
    tail = p.reason.split("(sweeping the self-motion either way instead: ")[1]
    assert tail.count("joint limit reached at s = ") == 2


def test_self_motion_direction_is_a_unit_null_vector_of_the_task_keeping_its_sign(ik):
    q = np.radians(LIMIT_BY_BRANCH[0])
    sweep = SelfMotion(ik.kernel, list(range(MODEL.n)), rate=2.0, cap=math.radians(1.0))
    v = sweep.direction(q)
    assert np.linalg.norm(v) == pytest.approx(1.0)
    J = MODEL.jacobian(q)
    _, grad, offset = MODEL.elbow(q)
    assert np.abs(J @ v).max() < 1e-9 and abs(offset * grad @ v) < 1e-9
    # nearby, the direction does not flip; a small step moves the hand by second order only
    q2 = q + 1e-3 * v
    assert float(sweep.direction(q2) @ v) > 0.99
    dq = sweep(q, 0.001)
    assert np.abs(dq).max() == pytest.approx(0.002 * np.abs(sweep.direction(q)).max(), rel=1e-6)
    assert np.abs(sweep(q, 1.0)).max() == pytest.approx(math.radians(1.0))
    T0, T1 = MODEL.fk(q), MODEL.fk(q + dq)
    assert 1000.0 * np.linalg.norm(T1[:3, 3] - T0[:3, 3]) < 0.01
    with pytest.raises(ValueError, match="one redundant joint"):
        SelfMotion(ik.kernel, list(range(1, MODEL.n)), rate=2.0, cap=0.01)


def test_no_sweep_for_move_arm_c7(ik):
    # J0 fixed: no redundant joint is left, the first pass's refusal stands without a sweep
    q, goal = np.radians(LIMIT_BY_BRANCH[0]), np.radians(LIMIT_BY_BRANCH[1])
    p = plan_cartesian_move(MODEL, ik, q, MODEL.fk(goal), MODEL.elbow_angle(goal), 1.0, j0_goal=goal[0],
                            settings=SETTINGS)
    assert "sweeping the self-motion" not in p.reason and "swept" not in p.summary


def spread_cases(spread_deg, count, seed):
    """The joint-spread setup of bench/bench_cartesian_line.py (random start, goal = pose of start +- spread)."""
    rng = np.random.default_rng(seed)
    lo, hi = MODEL.limits.lower, MODEL.limits.upper
    mid, half = 0.5 * (lo + hi), 0.5 * (hi - lo)
    reach = IKSolver(MODEL, library_size=0)
    cases = []
    while len(cases) < count:
        q = rng.uniform(mid - 0.85 * half, mid + 0.85 * half)
        if MODEL.elbow(q)[2] < 0.020 or reach.wrist_distance(MODEL.fk(q)) > reach.max_reach - 0.025:
            continue
        goal = np.clip(q + np.radians(rng.uniform(-spread_deg, spread_deg, MODEL.n)), mid - 0.85 * half,
                       mid + 0.85 * half)
        cases.append((q, goal))
    return cases


def test_seeded_joint_spread_of_30_deg_is_planned(ik):
    planned, refusals = 0, []
    for q, goal in spread_cases(30.0, 20, seed=7):
        p = plan_cartesian_move(MODEL, ik, q, MODEL.fk(goal), MODEL.elbow_angle(goal), 1.0, settings=SETTINGS)
        planned += p.success
        if not p.success:
            refusals.append(p)
    assert planned >= 19, [p.reason for p in refusals]
    for p in refusals:
        assert p.path_fault is not None and " at s = " in p.reason


def test_path_time_law_slows_a_fast_passage_to_the_limits():
    # One joint turns 90 deg within about 1 % of the path (an arctangent), another moves evenly.
    s = np.concatenate((np.linspace(0.0, 0.45, 46)[:-1], np.linspace(0.45, 0.55, 401)[:-1],
                        np.linspace(0.55, 1.0, 46)))
    w = 0.004
    q = np.stack((np.arctan((s - 0.5) / w) / math.pi * math.radians(90.0), 0.2 * s), axis=1)
    vmax, amax = np.array([0.6, 0.5]), np.array([1.2, 1.0])
    nominal = 30.0 * (s * (1.0 - s)) ** 2 / 1.0 * 4.0  # a quintic-like rate: 0 at the ends
    t, sdot, sddot = path_time_law(s, q, nominal, vmax, amax)
    assert sdot[0] == 0.0 and sdot[-1] == 0.0 and np.all(np.diff(t) > 0)
    assert np.all(sdot <= nominal + 1e-12)
    times = np.linspace(0.0, t[-1], int(t[-1] / 0.001) + 1)
    s_t, _ = path_parameter_at(times, t, sdot, sddot, s)
    assert np.all(np.diff(s_t) >= 0.0) and s_t[-1] == pytest.approx(1.0)
    Q = np.stack([np.interp(s_t, s, q[:, j]) for j in range(2)], axis=1)
    QD = np.gradient(Q, times, axis=0)
    assert np.all(np.abs(QD).max(axis=0) <= vmax * 1.02)
    # slowed to the speed limit of joint 0, not below it: its peak speed is close to the limit, and the
    # passage (s in [0.49, 0.51]) takes at least the time that joint needs for it at its limit
    assert np.abs(QD[:, 0]).max() >= 0.9 * vmax[0]
    inside = times[(s_t >= 0.49) & (s_t <= 0.51)]
    turn = np.interp(0.51, s, q[:, 0]) - np.interp(0.49, s, q[:, 0])
    assert inside[-1] - inside[0] >= turn / vmax[0] * 0.98
    assert inside[-1] - inside[0] <= 0.5 * t[-1]
