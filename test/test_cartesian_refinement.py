"""Cartesian lines where the IK jumps between samples: bisection refinement, slowed passages, named refusals."""

import dataclasses
import math

import numpy as np
import pytest

from dexter_model import RobotModel
from dexter_planner.ik import IKSolver
from dexter_planner.path import PathFault
from dexter_planner.planning import PlannerSettings, plan_cartesian_move
from dexter_planner.timing import path_parameter_at, path_time_law

MODEL = RobotModel.from_yaml("dexter")
SETTINGS = PlannerSettings.from_config(MODEL.config)
# What the planner did before the refinement: any step above the limit between samples refused the line.
NO_BISECTION = dataclasses.replace(SETTINGS, max_bisections=0)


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


def test_singular_crossing_is_refused_with_its_figures(ik):
    # The shoulder-wrist line passes the vertical, where the elbow angle has no reference: the requested
    # elbow angle cannot be followed continuously.
    p = plan(ik, [105.32, -91.66, -32.91, -37.13, -79.01, 25.83, 60.68, -38.0],
             [148.75, -56.0, -77.42, -5.1, -33.09, -10.5, 69.52, -21.35])
    assert not p.success
    assert p.path_fault is PathFault.SINGULAR
    assert p.reason.startswith("singular crossing at s = 0.73")
    assert "smallest singular value of the pose + elbow Jacobian" in p.reason
    tilt = float(p.reason.split("that line ")[1].split(" deg from vertical")[0])
    assert tilt < 0.01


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
