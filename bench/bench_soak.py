"""Soak: thousands of random moves through the whole suite in fast mode, every joint_states checked.

Starts driver (fast mode), planner and controller from their console scripts in a private
loopback domain (60-80) and runs random moves one after the other
(:mod:`dexter_testing.random_moves`, :mod:`dexter_testing.move_loop`): joint moves, Cartesian
lines (``move_arm_c``) and ``move_arm_c7`` lines, each to a target within +-30 deg of the measured
joint vector on every joint (Cartesian targets are the FK of such a vector: reachable), velocity
ratio uniform in [0.3, 1], about 10 % of them stopped mid-way (``wait: false``, ``stop`` at a random
progress, then wait for rest). Every move that runs to its end is checked for the motion accuracy
(joint goal tolerance, 0.05 mm). A :class:`~dexter_testing.invariants.JointStateMonitor` checks every
``joint_states`` message. The resident memory (``VmRSS``) of each node process and of the driver's
read server is taken after the warm-up moves and at the end.

Targets: 0 unexpected failures, 0 joint_states violations, RSS growth <= 5 MB per process over
2,000 moves.

Usage::

    .venv/bin/python bench/bench_soak.py [--moves 2000] [--warm-up 20] [--seed 1] [--quick] [--domain N]
                                         [--transmission cable|rigid]
"""

import argparse
import os
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))

from _report import machine_line, table  # noqa: E402

from dexter_testing.environment import BENCH_DOMAINS, isolate  # noqa: E402

TARGET_RSS_GROWTH_MB = 5.0
TARGET_MOVES = 2000
MB = 1024.0 * 1024.0


def print_failures(failures, limit=50):
    for result in failures[:limit]:
        print(f"  {result.report()}")
    if len(failures) > limit:
        print(f"  ... and {len(failures) - limit} more")


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--moves", type=int, default=TARGET_MOVES, help=f"moves after the warm-up ({TARGET_MOVES})")
    parser.add_argument("--quick", action="store_true", help="200 moves")
    parser.add_argument("--warm-up", type=int, default=20, help="moves before the first RSS sample (20)")
    parser.add_argument("--seed", type=int, default=1, help="seed of the random moves (1)")
    parser.add_argument("--stop-probability", type=float, default=0.1, help="share of moves stopped mid-way (0.1)")
    parser.add_argument("--domain", type=int, default=None, help="ROS_DOMAIN_ID (60-80; default: a free one)")
    parser.add_argument("--transmission", choices=("cable", "rigid"), default="cable",
                        help="the driver's transmission (cable)")
    args = parser.parse_args(argv)
    moves = 200 if args.quick and args.moves == TARGET_MOVES else args.moves
    domain = isolate(BENCH_DOMAINS, domain=args.domain, probe=True)

    import rclpy

    from dexter_common.topics import SERVICE_QOS
    from dexter_model import RobotModel
    from dexter_testing.client import RosClient
    from dexter_testing.invariants import JointStateMonitor
    from dexter_testing.move_loop import MoveLoop, Outcome, run_moves, summarize
    from dexter_testing.random_moves import RandomMoves
    from dexter_testing.suite import Suite, home_arm

    model = RobotModel.from_yaml("dexter")
    print(f"bench_soak: {args.warm_up} warm-up + {moves} random moves (seed {args.seed}), driver fast mode, "
          f"{args.transmission} transmission")
    print(machine_line())
    print(f"ROS_DOMAIN_ID {domain}, discovery LOCALHOST")
    rclpy.init()
    suite = Suite(driver_params={"transmission": args.transmission})
    client = RosClient("dexter_bench_soak", service_qos=SERVICE_QOS)
    monitor = JointStateMonitor(model, name="dexter_bench_soak_monitor")
    violations, more = [], 0
    results = []
    rss = {}
    wall0 = time.monotonic()
    try:
        suite.wait_ready(client)
        home_arm(client, model.to_user(model.home))
        loop = MoveLoop(client, model)
        generator = RandomMoves(model, seed=args.seed, stop_probability=args.stop_probability)

        def progress(n, result, elapsed):
            nonlocal more
            new, extra = monitor.take_new()
            violations.extend(new)
            more += extra
            if result.outcome == Outcome.FAILED:
                print(f"  move {n}: UNEXPECTED FAILURE after {result.wall_s:.1f} s wall: {result.report()}", flush=True)
            if n % 100 == 0:
                now = suite.rss()
                print(f"  {n} moves in {elapsed:.0f} s wall; joint_states violations so far {len(violations) + more}; "
                      "RSS MB " + ", ".join(f"{k} {v / MB:.1f}" for k, v in now.items()), flush=True)

        results += run_moves(loop, generator, args.warm_up, on_result=progress)
        time.sleep(1.0)
        rss["after warm-up"] = suite.rss()
        soak_start = time.monotonic()
        results += run_moves(loop, generator, moves,
                             on_result=lambda n, r, e: progress(args.warm_up + n, r, e),
                             stop_when=lambda: bool(suite.dead()))
        soak_wall = time.monotonic() - soak_start
        time.sleep(1.0)
        rss["end"] = suite.rss()
        new, extra = monitor.take_new()
        violations.extend(new)
        more += extra
        checked = dict(monitor.received)
    finally:
        monitor.close()
        client.close()
        rclpy.try_shutdown()
        exits = suite.stop()

    s = summarize(results)
    counts = s["counts"]
    print(f"\n{s['moves']} moves in {time.monotonic() - wall0:.0f} s wall ({soak_wall:.0f} s after the warm-up; "
          f"load average now {os.getloadavg()[0]:.2f})")
    kinds = {}
    for r in results:
        kinds[r.move.kind.value] = kinds.get(r.move.kind.value, 0) + 1
    print("moves by service: " + ", ".join(f"move_arm_{k} {v}" for k, v in sorted(kinds.items())))
    print("outcomes: " + ", ".join(f"{o.value} {n}" for o, n in counts.items()))
    print(f"largest final errors: joint {s['joint_error_deg']:.4f} deg, position {s['position_error_mm']:.4f} mm, "
          f"orientation {s['orientation_error_deg']:.4f} deg, elbow {s['elbow_error_deg']:.4f} deg")
    print("joint_states checked: " + ", ".join(f"{n} on {t}" for t, n in sorted(checked.items())))
    n_violations = len(violations) + more
    if violations:
        print(monitor.report(violations, more))
    if s["infeasible"]:
        print(f"\nrefused as infeasible ({len(s['infeasible'])}; the planner names the cause):")
        for r in s["infeasible"]:
            print(f"  move_arm_{r.move.kind.value}: {r.message}")
    failures = s["failures"]
    if failures:
        print(f"\nunexpected failures ({len(failures)}):")
        print_failures(failures)
    rows, growth = [], {}
    for name in rss["end"]:
        before, after = rss["after warm-up"].get(name, float("nan")), rss["end"][name]
        growth[name] = (after - before) / MB
        rows.append([name, f"{before / MB:.1f}", f"{after / MB:.1f}", f"{growth[name]:+.2f}"])
    print()
    print(table(["process", "RSS after warm-up MB", "RSS at end MB", "growth MB"], rows))
    scale = "" if moves >= TARGET_MOVES else f" (over {moves} moves, not {TARGET_MOVES})"
    worst = max(growth.values())
    print("\nComparison against the targets:")
    print(f"  moves done: {s['moves']} of {args.warm_up + moves}  {'PASS' if s['moves'] == args.warm_up + moves else 'FAIL'}")
    print(f"  unexpected failures: {len(failures)} ({len(s['beyond_wall_budget'])} of them planner and controller "
          f"missing the driver's wall-clock response budget)  (target 0)  {'PASS' if not failures else 'FAIL'}")
    print(f"  joint_states limit violations: {n_violations}  (target 0)  {'PASS' if not n_violations else 'FAIL'}")
    print(f"  largest RSS growth: {worst:+.2f} MB{scale}  (target <= {TARGET_RSS_GROWTH_MB} MB)  "
          f"{'PASS' if worst <= TARGET_RSS_GROWTH_MB else 'FAIL'}")
    for name, code in exits.items():
        node = suite.nodes[name]
        if code != 0 or node.problems():
            print(f"  {name} exited {code}; log {node.log.name}:")
            for line in node.problems()[:10]:
                print(f"    {line}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
