"""Checks of FollowJointTrajectory goals and the JTC tolerance rule, without ROS."""

import math

import numpy as np
import pytest

from dexter_model import RobotModel
from dexter_model.motion_state import ErrorCode
from dexter_model.trajectory_goal import (GoalPoint, JointToleranceSpec, RequestedTolerances, ResolvedTolerances,
                                          check_trajectory_goal, resolve_tolerance, resolve_tolerances)

MODEL = RobotModel.from_yaml("dexter")
NAMES = MODEL.joint_names
HOME = MODEL.home
START_TOL = math.radians(1.0)
NOW = 10_000_000_000  # 10 s


def check(names, points, measured=HOME, **kwargs):
    return check_trajectory_goal(MODEL, names, points, measured, kwargs.pop("now_ns", NOW), START_TOL, **kwargs)


def line(q0, q1, times, with_velocity=False, with_acceleration=False):
    """Points on the straight joint line q0 -> q1 at the given times (velocities 0 at both ends)."""
    out = []
    for k, t in enumerate(times):
        s = t / times[-1]
        q = q0 + s * (np.asarray(q1) - q0)
        v = () if not with_velocity else tuple(np.zeros(len(q0)) if k in (0, len(times) - 1)
                                               else (np.asarray(q1) - q0) / times[-1])
        a = () if not with_acceleration else tuple(np.zeros(len(q0)))
        out.append(GoalPoint(t, tuple(q), v, a))
    return out


def test_a_full_goal_comes_back_in_model_order_with_its_arrays():
    q1 = HOME + np.radians([5, -5, 5, -5, 5, -5, 5, -5])
    goal = check(NAMES, line(HOME, q1, [0.0, 1.0, 2.0], True, True))
    assert goal.success, goal.reason
    np.testing.assert_array_equal(goal.times, [0.0, 1.0, 2.0])
    np.testing.assert_allclose(goal.positions[-1], q1)
    assert goal.velocities.shape == (3, 8) and goal.accelerations.shape == (3, 8)
    assert goal.start_ns == 0
    assert np.all(goal.tolerances.path_position == 0.0) and goal.tolerances.goal_time == 0.0


def test_joints_in_any_order_and_a_subset_hold_the_others_at_the_measured_position():
    measured = HOME + np.radians([1, 2, 3, 4, 5, 6, 7, 8]) * 0.1
    names = ["J5", "J0"]
    goal = check(names, [GoalPoint(0.0, (measured[5], measured[0])), GoalPoint(1.5, (0.2, -0.3))], measured)
    assert goal.success, goal.reason
    assert goal.positions[-1][5] == 0.2 and goal.positions[-1][0] == -0.3
    held = [1, 2, 3, 4, 6, 7]
    np.testing.assert_array_equal(goal.positions[:, held], np.tile(measured[held], (2, 1)))
    assert goal.velocities is None and goal.accelerations is None


@pytest.mark.parametrize("names, text", [
    ([], "joint_names is empty"),
    (["J0", "J9"], "unknown joint 'J9'"),
    (["J2", "J2"], "joint 'J2' appears twice"),
])
def test_bad_joint_names_are_invalid_joints(names, text):
    goal = check(names, [GoalPoint(1.0, tuple(0.0 for _ in names))])
    assert not goal.success and goal.error_code == ErrorCode.INVALID_JOINTS and text in goal.reason


def test_multi_dof_goals_are_refused():
    goal = check(NAMES, [GoalPoint(1.0, tuple(HOME))], multi_dof_joint_count=1)
    assert goal.error_code == ErrorCode.INVALID_JOINTS and "multi_dof" in goal.reason


def points_with(k, **fields):
    """Three points on the line to home + 2 deg, point ``k`` changed by ``fields``."""
    pts = line(HOME, HOME + math.radians(2.0), [0.0, 1.0, 2.0])
    pts[k] = GoalPoint(**{**pts[k].__dict__, **fields})
    return pts


@pytest.mark.parametrize("points, text", [
    ([], "no points"),
    (points_with(2, time_from_start=1.0), "point 2: time_from_start 1 s is not after point 1's 1 s"),
    (points_with(1, time_from_start=-0.5), "point 1: time_from_start -0.5 s must be finite and >= 0"),
    (points_with(1, time_from_start=math.inf), "point 1: time_from_start inf s"),
    (points_with(1, positions=(0.0,) * 7), "point 1: positions has 7 values, expected 8"),
    (points_with(1, positions=(math.nan,) + (0.0,) * 7), "point 1: positions[0] is not finite (nan)"),
    (points_with(1, velocities=(0.0,) * 8), "point 0: velocities has 0 values, expected 8"),
    (points_with(2, effort=(0.0,) * 8), "point 2: effort is not supported"),
    (points_with(1, positions=tuple(HOME + [0, 0, 0, 0, 0, 0, 0, math.radians(121)])),
     "point 1: J7 position 121.000 deg outside its limits [-120.000 deg, 120.000 deg]"),
])
def test_malformed_or_out_of_limit_points_are_invalid_goals(points, text):
    goal = check(NAMES, points)
    assert not goal.success and goal.error_code == ErrorCode.INVALID_GOAL
    assert text in goal.reason, goal.reason


def test_speeds_and_accelerations_above_the_limits_name_point_joint_and_limit():
    pts = line(HOME, HOME + math.radians(20.0), [0.0, 1.0, 2.0], True, True)
    fast = list(pts[1].velocities)
    fast[3] = math.radians(36.0)  # J3 limit 35 deg/s
    goal = check(NAMES, pts[:1] + [GoalPoint(1.0, pts[1].positions, tuple(fast), pts[1].accelerations)] + pts[2:])
    assert goal.error_code == ErrorCode.INVALID_GOAL
    assert goal.reason == "point 1: J3 speed 36.000 deg/s above its limit 35.000 deg/s"
    strong = [0.0] * 8
    strong[0] = -math.radians(51.0)  # J0 limit 50 deg/s^2, either sign
    goal = check(NAMES, pts[:2] + [GoalPoint(2.0, pts[2].positions, pts[2].velocities, tuple(strong))])
    assert goal.reason == "point 2: J0 acceleration 51.000 deg/s^2 above its limit 50.000 deg/s^2"
    at_limit = list(pts[1].velocities)
    at_limit[3] = math.radians(35.0)
    assert check(NAMES, pts[:1] + [GoalPoint(1.0, pts[1].positions, tuple(at_limit), pts[1].accelerations)]
                 + pts[2:]).success


def test_accelerations_need_velocities_and_the_last_point_rests():
    pts = line(HOME, HOME + 0.01, [0.0, 1.0])
    goal = check(NAMES, [GoalPoint(p.time_from_start, p.positions, (), (0.0,) * 8) for p in pts])
    assert goal.error_code == ErrorCode.INVALID_GOAL and "accelerations given without velocities" in goal.reason
    moving = [GoalPoint(p.time_from_start, p.positions, (0.01,) * 8) for p in pts]
    goal = check(NAMES, moving)
    assert goal.error_code == ErrorCode.INVALID_GOAL and "(the last): J0 velocity" in goal.reason


def test_a_first_point_at_time_zero_must_be_near_the_measured_state():
    off = HOME.copy()
    off[4] += math.radians(1.5)
    goal = check(NAMES, [GoalPoint(0.0, tuple(off)), GoalPoint(1.0, tuple(HOME))])
    assert goal.error_code == ErrorCode.INVALID_GOAL
    assert goal.reason.startswith("point 0 (at time 0): J4 is 1.500 deg from the measured position 60.000 deg, "
                                  "more than the start tolerance 1.000 deg")
    # The same first point later than time 0 is reached from the measured state: accepted.
    assert check(NAMES, [GoalPoint(0.5, tuple(off)), GoalPoint(1.0, tuple(HOME))]).success


def test_header_stamps():
    pts = line(HOME, HOME + 0.01, [0.0, 1.0])
    over = check(NAMES, pts, stamp_ns=NOW - 1_500_000_000)
    assert over.error_code == ErrorCode.OLD_HEADER_TIMESTAMP and "ended 0.500 s ago" in over.reason
    assert check(NAMES, pts, stamp_ns=NOW - 500_000_000).start_ns == 0  # under way: starts at once
    assert check(NAMES, pts, stamp_ns=NOW + 2_000_000_000).start_ns == NOW + 2_000_000_000


def test_tolerances_are_kept_per_model_joint_with_their_jtc_values():
    pts = line(HOME, HOME + 0.01, [0.0, 1.0])
    goal = check(NAMES, pts, path_tolerance=[JointToleranceSpec("J3", 0.1, -1.0)],
                 goal_tolerance=[JointToleranceSpec("J6", -1.0, 0.2)], goal_time_tolerance_s=-1.0)
    assert goal.success, goal.reason
    t = goal.tolerances
    assert t.path_position[3] == 0.1 and t.path_velocity[3] == -1.0
    assert t.goal_position[6] == -1.0 and t.goal_velocity[6] == 0.2
    assert np.count_nonzero(t.path_position) == 1 and t.goal_time == -1.0


@pytest.mark.parametrize("kwargs, code, text", [
    ({"path_tolerance": [JointToleranceSpec("J8", 0.1)]}, ErrorCode.INVALID_JOINTS,
     "path_tolerance names unknown joint 'J8'"),
    ({"goal_tolerance": [JointToleranceSpec("J1", -0.5)]}, ErrorCode.INVALID_GOAL,
     "goal_tolerance of J1: position tolerance -0.5 is negative"),
    ({"path_tolerance": [JointToleranceSpec("J1", 0.0, math.nan)]}, ErrorCode.INVALID_GOAL,
     "path_tolerance of J1: velocity tolerance nan is not finite"),
    ({"goal_tolerance": [JointToleranceSpec("J1", 0.0, 0.0, 0.3)]}, ErrorCode.INVALID_GOAL,
     "acceleration tolerances are not supported"),
    ({"goal_time_tolerance_s": -0.5}, ErrorCode.INVALID_GOAL, "goal_time_tolerance -0.5 s must be > 0"),
    ({"component_tolerance_count": 1}, ErrorCode.INVALID_GOAL, "component_path_tolerance"),
])
def test_bad_tolerances_are_refused(kwargs, code, text):
    goal = check(NAMES, line(HOME, HOME + 0.01, [0.0, 1.0]), **kwargs)
    assert goal.error_code == code and text in goal.reason, goal.reason


def test_the_jtc_rule_of_one_tolerance():
    assert resolve_tolerance(0.5, 0.2) == 0.2  # given
    assert resolve_tolerance(0.5, 0.0) == 0.5  # default
    assert resolve_tolerance(0.5, -1.0) == 0.0  # erased: unchecked
    assert resolve_tolerance(0.5, -1.0 + 1e-9) == 0.0
    with pytest.raises(ValueError, match="negative"):
        resolve_tolerance(0.5, -0.9)


def test_resolved_tolerances_and_goal_time():
    n = 8
    defaults = ResolvedTolerances(np.full(n, 0.03), np.zeros(n), np.full(n, 1e-4), np.full(n, 0.01), 2.0)
    requested = RequestedTolerances.defaults(n)
    same = resolve_tolerances(defaults, requested)
    np.testing.assert_array_equal(same.path_position, defaults.path_position)
    assert same.goal_time == 2.0
    requested = RequestedTolerances(np.r_[-1.0, np.zeros(7)], np.r_[0.0, 0.5, np.zeros(6)], np.zeros(n),
                                    np.full(n, -1.0), -1.0)
    resolved = resolve_tolerances(defaults, requested)
    assert resolved.path_position[0] == 0.0 and resolved.path_position[1] == 0.03
    assert resolved.path_velocity[1] == 0.5
    assert np.all(resolved.goal_velocity == 0.0) and resolved.goal_time == math.inf
    assert resolve_tolerances(defaults, RequestedTolerances(*([np.zeros(n)] * 4), 0.25)).goal_time == 0.25
