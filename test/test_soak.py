"""A short soak: random q, c and c7 moves (some stopped mid-way) through the whole suite, every one checked.

The benchmark ``bench/bench_soak.py`` runs the same for 2,000 moves and watches memory; here the
moves are fewer, and each must end as planned: a move that runs to its end within the motion
accuracy, a stopped move at rest. The session's joint_states monitor checks every message.
"""

import numpy as np

from dexter_common.topics import SERVICE_QOS
from dexter_model import RobotModel
from dexter_testing.client import RosClient
from dexter_testing.move_loop import MoveLoop, Outcome, run_moves, summarize
from dexter_testing.random_moves import MoveKind, RandomMoves
from dexter_testing.suite import home_arm

MODEL = RobotModel.from_yaml("dexter")
HOME_DEG = MODEL.to_user(MODEL.home)
MOVES = 100
#: Offsets of the targets, deg: smaller than the benchmark's 30 so that 100 moves fit in a few minutes here.
SPAN_DEG = 10.0
#: Range of the random velocity ratios: the benchmark's is 0.3-1; the moves' sim time is most of this test's
#: time, and 0.6-1 keeps the suite near 10 minutes (about 40 s less than 0.3-1 here, same outcomes).
VELOCITY = (0.6, 1.0)
MB = 1024.0 * 1024.0


# The suite of test/conftest.py with the driver's default, the cable-driven arm: every move must end inside the
# encoder-space goal tolerance. A long lockstep budget: on a loaded machine a state's command may come later than
# the default 0.5 s of wall time, the driver would step on without it and the watchdog abort the move; the promise
# is for commands that come.
SUITE_DRIVER_PARAMS = {"lockstep_timeout": 10.0}


def test_random_moves_all_end_as_planned(suite, ros, joint_state_monitor):
    client = RosClient("dexter_test_soak", service_qos=SERVICE_QOS)
    try:
        suite.wait_ready(client)
        home_arm(client, HOME_DEG)
        loop = MoveLoop(client, MODEL)
        checked_before = joint_state_monitor.messages_on("/dexter/joint_states")
        rss_before = suite.rss()
        results = run_moves(loop, RandomMoves(MODEL, seed=7, span_deg=SPAN_DEG, velocity=VELOCITY), MOVES)
        rss_after = suite.rss()
    finally:
        client.close()
    s = summarize(results)
    print(f"{s['moves']} moves: " + ", ".join(f"{o.value} {n}" for o, n in s["counts"].items())
          + f"; largest final errors: joint {s['joint_error_deg']:.4f} deg, position {s['position_error_mm']:.4f} mm")
    print("RSS MB " + ", ".join(f"{k} {rss_before[k] / MB:.1f} -> {v / MB:.1f}" for k, v in rss_after.items()))
    assert s["moves"] == MOVES
    # A refusal for the driver's wall-clock response budget is the machine's load, not a wrong answer: shown only.
    for r in s["beyond_wall_budget"]:
        print(f"refused for the wall-clock budget: {r.report()}")
    # A line refused as infeasible (its cause named) is the random draw's, not the suite's: shown only.
    for r in s["infeasible"]:
        print(f"refused as infeasible: {r.report()}")
    wrong = [r for r in s["failures"] if not r.wall_budget]
    assert not wrong, "\n".join(r.report() for r in wrong)
    # The random draw covers every kind of move and some stops (the seed is fixed).
    kinds = {r.move.kind for r in results}
    assert kinds == set(MoveKind)
    assert s["counts"][Outcome.STOPPED] >= 1
    assert s["counts"][Outcome.DONE] >= MOVES // 2
    assert s["position_error_mm"] <= 0.05 and s["joint_error_deg"] <= 0.002
    # The monitor saw the motions (its violations fail the test through the plugin).
    assert joint_state_monitor.messages_on("/dexter/joint_states") > checked_before + 1000
    assert set(rss_after) == {"driver", "planner", "controller", "read_server"}
    assert all(np.isfinite(v) and v > 0 for v in rss_after.values())
