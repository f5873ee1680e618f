"""The random moves of the soak and load runs (no ROS): within reach of the current joint vector, well-conditioned."""

import numpy as np

from dexter_model import RobotModel
from dexter_testing.move_loop import MoveResult, Outcome, joint_goal_tolerance_deg, summarize
from dexter_testing.random_moves import MoveKind, RandomMoves
from dexter_testing.read_load import LoadCounts

MODEL = RobotModel.from_yaml("dexter")
HOME_DEG = MODEL.to_user(MODEL.home)


def test_targets_stay_near_the_current_joint_vector_and_off_the_limits():
    generator = RandomMoves(MODEL, seed=11, span_deg=30.0, box_deg=60.0, margin_deg=10.0)
    q = HOME_DEG.copy()
    lower = np.maximum(HOME_DEG - 60.0, MODEL.to_user(MODEL.limits.lower) + 10.0)
    upper = np.minimum(HOME_DEG + 60.0, MODEL.to_user(MODEL.limits.upper) - 10.0)
    for _ in range(300):
        move = generator.next(q)
        assert np.all(np.abs(move.q_deg - q) <= 30.0 + 1e-9)
        assert np.all(move.q_deg >= lower - 1e-9) and np.all(move.q_deg <= upper + 1e-9)
        assert 0.3 <= move.velocity <= 1.0
        q = move.q_deg  # a random walk, as the soak makes it


def test_cartesian_targets_are_the_fk_of_a_well_conditioned_joint_vector():
    generator = RandomMoves(MODEL, seed=12, kinds=(MoveKind.CARTESIAN, MoveKind.CARTESIAN_J0))
    home_manipulability = MODEL.manipulability(MODEL.home)
    for _ in range(100):
        move = generator.next(HOME_DEG)
        q = MODEL.from_user(move.q_deg)
        np.testing.assert_allclose(move.p, MODEL.pose(q), atol=1e-9)
        assert move.elbow_deg == np.degrees(MODEL.elbow_angle(q))
        assert move.j0_deg == move.q_deg[0]
        assert MODEL.elbow(q)[2] >= 0.020
        assert MODEL.manipulability(q) >= 0.3 * home_manipulability


def test_kinds_stops_and_seed():
    moves = [RandomMoves(MODEL, seed=5, stop_probability=0.1).next(HOME_DEG) for _ in range(1)]
    again = [RandomMoves(MODEL, seed=5, stop_probability=0.1).next(HOME_DEG) for _ in range(1)]
    np.testing.assert_array_equal(moves[0].q_deg, again[0].q_deg)  # repeatable from its seed
    generator = RandomMoves(MODEL, seed=6, stop_probability=0.1)
    draws = [generator.next(HOME_DEG) for _ in range(1000)]
    assert {m.kind for m in draws} == set(MoveKind)
    stops = [m.stop_at for m in draws if m.stop_at is not None]
    assert 60 <= len(stops) <= 140  # about 10 %
    assert all(0.1 <= s <= 0.8 for s in stops)
    assert all(m.stop_at is None for m in (RandomMoves(MODEL, seed=6, stop_probability=0.0).next(HOME_DEG)
                                           for _ in range(200)))


def test_joint_goal_tolerance_comes_from_the_controller_constraints():
    tolerance = joint_goal_tolerance_deg(MODEL)
    constraints = MODEL.config["controller"]["constraints"]
    assert tolerance.tolist() == [constraints[name]["goal_deg"] for name in MODEL.joint_names]


def test_load_counts_add_up_and_lost_is_timeouts_not_answered_late():
    total = LoadCounts()
    total.add(dict(requests=10, answered=8, timeouts=2, late=1, failures=1, messages=["a"],
                   round_trips_ms=[1.0, 2.0], elapsed_s=3.0))
    total.add(dict(requests=5, answered=5, timeouts=0, late=0, failures=0, messages=[],
                   round_trips_ms=[3.0], elapsed_s=4.0))
    assert (total.workers, total.requests, total.answered, total.timeouts, total.lost, total.failures) == (2, 15, 13, 2, 1, 1)
    assert total.percentile(50) == 2.0 and total.elapsed_s == 4.0 and total.messages == ["a"]


def test_only_a_refusal_for_the_wall_clock_budget_counts_as_one():
    move = RandomMoves(MODEL, seed=1).next(HOME_DEG)
    budget = MoveResult(move, Outcome.FAILED, "no answer from the planner and controller within 2.0 s (...)")
    refused = MoveResult(move, Outcome.FAILED, "planner refused the motion: IK fails")
    done = MoveResult(move, Outcome.DONE, "goal reached", joint_error_deg=0.001)
    assert budget.wall_budget and not refused.wall_budget and not done.wall_budget
    s = summarize([budget, refused, done])
    assert s["failures"] == [budget, refused] and s["beyond_wall_budget"] == [budget]
    assert s["counts"][Outcome.DONE] == 1 and s["joint_error_deg"] == 0.001


def test_a_line_refused_with_a_named_cause_is_infeasible_and_any_other_refusal_a_failure():
    from dexter_testing.move_loop import _refusal
    from dexter_testing.random_moves import MoveKind

    generator = RandomMoves(MODEL, seed=3)
    moves = {}
    while len(moves) < len(MoveKind):
        move = generator.next(HOME_DEG)
        moves.setdefault(move.kind, move)
    limit = ("planner refused the motion: joint limit reached at s = 0.4228 (108.2 mm along the line): "
             "J7 at its limit -120.0 deg")
    assert _refusal(moves[MoveKind.CARTESIAN_J0], limit) == Outcome.INFEASIBLE
    assert _refusal(moves[MoveKind.CARTESIAN], "planner refused the motion: singular crossing at s = 0.5 (...)") \
        == Outcome.INFEASIBLE
    assert _refusal(moves[MoveKind.CARTESIAN], "planner refused the motion: workspace exit at s = 0.9") \
        == Outcome.INFEASIBLE
    # The solver losing the path, a joint move refused, or anything else: unexpected.
    assert _refusal(moves[MoveKind.CARTESIAN], "planner refused the motion: IK lost the path at s = 0.3") \
        == Outcome.FAILED
    assert _refusal(moves[MoveKind.JOINT], limit) == Outcome.FAILED
    assert _refusal(moves[MoveKind.CARTESIAN], "busy: motion 3 is running") == Outcome.FAILED
    infeasible = MoveResult(moves[MoveKind.CARTESIAN_J0], Outcome.INFEASIBLE, limit)
    s = summarize([infeasible])
    assert s["failures"] == [] and s["infeasible"] == [infeasible]
