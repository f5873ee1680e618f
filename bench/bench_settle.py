"""Settling of the cable arm at the goal: random joint moves with and without the integral boost at standstill.

The driver core and the tracker without ROS (``dexter_testing.closed_loop``), the cable-driven Dexter:
a random walk of joint moves, each to a target within +-30 deg of the one before on every joint (inside
the limits by 0.2 rad), velocity ratio uniform in [0.3, 1], the same seeded moves twice: once with the
configured ``transmission.standstill_integral`` and once with its boost at 0 (the servo before it).
Then the same for the soak's move that ended ABORTED (a wrist motor stuck past its reference: see
``config/dexter.yaml``), from 40 approaches: the one after which it stalls again without the boost
(``dexter_testing.settle_cases.SOAK_WRIST_STALL``) and 39 random ones.

Per run: moves that did not end SUCCEEDED (the goal held 0.1 s within 2 s of the planned end), the time
from the planned end to SUCCEEDED (median, p90, max), and the largest final joint error in encoder space.

Target: 0 moves not succeeded; the boost must not lengthen the settling tail.

Usage::

    .venv/bin/python bench/bench_settle.py [--moves 200] [--seed 11] [--approaches 40] [--quick]
"""

import argparse
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))

from _report import machine_line, pct, table  # noqa: E402

from dexter_model import RobotModel  # noqa: E402
from dexter_testing.closed_loop import make_setup, plan_joint, run_move  # noqa: E402
from dexter_testing.settle_cases import SOAK_WRIST_STALL  # noqa: E402

#: How long each move holds after its terminal status before the next one, s.
SETTLE_S = 0.02


def model_with_boost(boost):
    """The Dexter model with ``standstill_integral.boost`` set to ``boost`` (None: as configured)."""
    model = RobotModel.from_yaml("dexter")
    if boost is not None:
        model.config["transmission"]["standstill_integral"]["boost"] = float(boost)
    return model


def random_walk(model, moves, seed):
    """``moves`` (goal rad, velocity ratio) pairs of a seeded random walk from home."""
    rng = np.random.default_rng(seed)
    lower, upper = model.limits.lower + 0.2, model.limits.upper - 0.2
    q, walk = model.home.copy(), []
    for _ in range(moves):
        q = np.clip(q + np.radians(rng.uniform(-30.0, 30.0, model.n)), lower, upper)
        walk.append((q.copy(), float(rng.uniform(0.3, 1.0))))
    return walk


def soak_approaches(model, count, seed):
    """``count`` (pre-position rad, velocity ratio) approaches to the soak move's start: the stalling one
    (None: the case's own), then random ones."""
    rng = np.random.default_rng(seed)
    start = SOAK_WRIST_STALL.start(model)
    lower, upper = model.limits.lower + 0.1, model.limits.upper - 0.1
    return [(None, None)] + [
        (np.clip(start + np.radians(rng.uniform(-30.0, 30.0, model.n)), lower, upper), float(rng.uniform(0.3, 1.0)))
        for _ in range(count - 1)]


def outcome(trace, goal):
    """(succeeded, s from the planned end to the terminal status, largest final error deg) of a move."""
    error = float(np.degrees(np.abs(trace.final_q_encoder - goal)).max())
    return trace.succeeded, trace.achieved_duration - trace.planned_duration, error


def settle(setup, goal, velocity):
    """Run one joint move; returns its ``outcome``."""
    move = plan_joint(setup, goal, velocity)
    if not move.success:
        raise RuntimeError(f"the planner refused a benchmark move: {move.reason}")
    return outcome(run_move(setup, move, settle_s=SETTLE_S), goal)


def run_walk(boost, walk):
    setup = make_setup(model=model_with_boost(boost))
    try:
        return [settle(setup, goal, velocity) for goal, velocity in walk]
    finally:
        setup.close()


def run_soak_move(boost, approaches):
    model = model_with_boost(boost)
    setup = make_setup(model=model)
    goal = SOAK_WRIST_STALL.goal(model)
    results = []
    try:
        for pre, velocity in approaches:
            SOAK_WRIST_STALL.approach(setup, pre, velocity, settle_s=SETTLE_S)
            results.append(outcome(SOAK_WRIST_STALL.to_goal(setup, settle_s=SETTLE_S), goal))
    finally:
        setup.close()
    return results


def row(name, results):
    ok = [r for r in results if r[0]]
    extra = [r[1] for r in ok]
    return [name, len(results), len(results) - len(ok), f"{pct(extra, 50):.3f}", f"{pct(extra, 90):.3f}",
            f"{max(extra):.3f}" if extra else "-", f"{max(r[2] for r in results):.5f}"]


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--moves", type=int, default=200, help="random walk moves (200)")
    parser.add_argument("--approaches", type=int, default=40, help="approaches to the soak move (40)")
    parser.add_argument("--seed", type=int, default=11, help="seed of the moves (11)")
    parser.add_argument("--quick", action="store_true", help="40 moves, 10 approaches")
    args = parser.parse_args(argv)
    moves, approaches = (40, 10) if args.quick else (args.moves, args.approaches)
    configured = RobotModel.from_yaml("dexter").config["transmission"]["standstill_integral"]
    print(f"bench_settle: {moves} random joint moves (seed {args.seed}) and the soak's move from {approaches} "
          f"approaches, cable arm, closed loop without ROS")
    print(machine_line())
    print(f"standstill_integral as configured: {configured}")
    walk = random_walk(RobotModel.from_yaml("dexter"), moves, args.seed)
    soak = soak_approaches(RobotModel.from_yaml("dexter"), approaches, args.seed + 1)
    rows, failed = [], {}
    t0 = time.monotonic()
    for boost, name in ((None, f"boost {configured['boost']}"), (0.0, "boost 0 (none)")):
        for kind, results in (("random walk", run_walk(boost, walk)), ("soak move", run_soak_move(boost, soak))):
            rows.append(row(f"{kind}, {name}", results))
            failed[(kind, boost)] = sum(not r[0] for r in results)
    print()
    print(table(["run", "moves", "not succeeded", "settle p50 s", "p90 s", "max s", "final error max deg"], rows))
    print(f"\n(settle: from the planned end to SUCCEEDED; {time.monotonic() - t0:.0f} s wall)")
    print("\nComparison against the target:")
    for kind in ("random walk", "soak move"):
        n = failed[(kind, None)]
        print(f"  {kind}: {n} not succeeded with the boost (target 0) {'PASS' if n == 0 else 'FAIL'}; "
              f"{failed[(kind, 0.0)]} without it")


if __name__ == "__main__":
    main()
