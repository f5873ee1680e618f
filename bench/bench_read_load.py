"""No answer lost: N client processes read the arm flat out while moves run, driver against bare rclpy.

Starts driver (fast mode), planner and controller from their console scripts and a bare rclpy
read server (``bench_read_latency.BARE_SERVER``: a plain node, rclpy's default service QoS on
both ends, keep-last 10) in a private loopback domain (60-80). Each phase runs ``--clients``
worker processes (:mod:`dexter_testing.read_load`: one rclpy context each, one call at a time,
alternating ``read_arm_q`` and ``read_arm_c``) for ``--duration`` wall seconds while this process
runs random joint, Cartesian and c7 moves in a loop (:mod:`dexter_testing.move_loop`, no stops):

1. driver: ``/dexter/read_arm_q`` + ``/dexter/read_arm_c``, clients with
   ``dexter_common.topics.SERVICE_QOS`` (keep-all, as the driver's services);
2. bare: ``/bench/read_arm_q`` + ``/bench/read_arm_c``, default QoS on both ends (the suite still
   runs the same moves, so the machine carries the same load);
3. with ``--bare-keep-all``: the bare server and its clients with ``SERVICE_QOS`` (what the QoS
   alone changes).

Per phase: requests, answers, timeouts (no answer within ``--timeout`` s), late and lost answers,
``success: false``, round trip p50/p99 (``call_async`` to the done callback), the driver's
``/diagnostics`` (overruns and skipped periods during the phase, real-time factor), the moves done
and their largest final errors. Targets (driver phase): 0 timeouts, 0 ``success: false``, every
move within 0.05 mm (Cartesian) / the joint goal tolerance. In fast mode a motion runs in lockstep,
unpaced, so ``overruns`` counts only idle steps behind the ``fast_idle_rtf`` pace; ``--mode realtime``
paces the driver to the wall clock, where they are the 1 kHz servo loop's.

Usage::

    .venv/bin/python bench/bench_read_load.py [--clients 8] [--duration 60] [--quick] [--bare-keep-all] [--mode realtime]
"""

import argparse
import os
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))

import numpy as np  # noqa: E402
from _report import machine_line, table  # noqa: E402
from bench_read_latency import BARE_SERVER  # noqa: E402

from dexter_testing.environment import BENCH_DOMAINS, isolate  # noqa: E402

#: Diagnostics counters reported as their change over a phase.
COUNTERS = ("overruns", "skipped_periods", "watchdog_trips", "refused_commands", "read_server_restarts")


def run_phase(name, services, qos, args, loop, generator, diagnostics):
    """One phase: the workers' counts, the moves' results, the diagnostics seen during it."""
    from dexter_testing.move_loop import MovesInBackground
    from dexter_testing.read_load import ReadLoad

    load = ReadLoad(services, workers=args.clients, duration_s=args.duration, qos=qos, timeout_s=args.timeout)
    try:
        load.wait_ready()
        before = [d for d in list(diagnostics) if d][-1:]  # the driver's last status before the phase
        first = len(diagnostics)
        with MovesInBackground(loop, generator) as background:
            load.go()
            counts = load.results()
        seen = before + [d for d in list(diagnostics)[first:] if d]
    finally:
        load.stop()
    moves = background.results
    if background.error is not None:
        print(f"  {name}: the move loop stopped early: {background.error}")
    print(f"  {name}: {counts.requests} requests, {counts.timeouts} timeouts, {counts.failures} success: false, "
          f"{len(moves)} moves", flush=True)
    return counts, moves, seen


def diagnostics_figures(seen):
    """Counter changes and the real-time factor over one phase's diagnostics."""
    if len(seen) < 2:
        return {key: "n/a" for key in COUNTERS}, float("nan"), float("nan")
    delta = {}
    for key in COUNTERS:
        try:
            delta[key] = int(seen[-1][key]) - int(seen[0][key])
        except (KeyError, ValueError):
            delta[key] = "n/a"
    rtf = np.array([float(d["real_time_factor"]) for d in seen[1:] if "real_time_factor" in d])
    return delta, float(np.median(rtf)) if rtf.size else float("nan"), float(rtf.min()) if rtf.size else float("nan")


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--clients", type=int, default=8, help="client processes (8)")
    parser.add_argument("--duration", type=float, default=None, help="wall seconds per phase (60; --quick 15)")
    parser.add_argument("--quick", action="store_true", help="15 s per phase")
    parser.add_argument("--timeout", type=float, default=5.0, help="wall seconds without an answer = timeout (5)")
    parser.add_argument("--bare-keep-all", action="store_true", help="a third phase: bare server, SERVICE_QOS")
    parser.add_argument("--no-bare", action="store_true", help="the driver phase only")
    parser.add_argument("--mode", choices=("fast", "realtime"), default="fast",
                        help="driver mode (fast; realtime: the servo loop paced at 1 kHz, where overruns matter)")
    parser.add_argument("--seed", type=int, default=2, help="seed of the random moves (2)")
    parser.add_argument("--domain", type=int, default=None, help="ROS_DOMAIN_ID (60-80; default: a free one)")
    args = parser.parse_args(argv)
    args.duration = args.duration or (15.0 if args.quick else 60.0)
    domain = isolate(BENCH_DOMAINS, domain=args.domain, probe=True)

    import rclpy
    from diagnostic_msgs.msg import DiagnosticArray

    from dexter_common.topics import SERVICE_QOS
    from dexter_model import RobotModel
    from dexter_testing.client import RosClient, diagnostic_values
    from dexter_testing.move_loop import CARTESIAN_POSITION_MM, MoveLoop, summarize
    from dexter_testing.processes import ChildProcess
    from dexter_testing.random_moves import RandomMoves
    from dexter_testing.suite import Suite, home_arm

    model = RobotModel.from_yaml("dexter")
    print(f"bench_read_load: {args.clients} client processes x {args.duration:g} s per phase, "
          f"read_arm_q / read_arm_c flat out while moves run (driver {args.mode} mode)")
    print(machine_line())
    print(f"ROS_DOMAIN_ID {domain}, discovery LOCALHOST; timeout {args.timeout:g} s")
    rclpy.init()
    suite = Suite(driver_params={"mode": args.mode})
    bare = {"default": ChildProcess.python(BARE_SERVER, "bare_read_server")}
    if args.bare_keep_all:  # the same server code in its own namespace
        bare["keep-all"] = ChildProcess([sys.executable, "-c", BARE_SERVER, "--keep-all", "--ros-args", "-r",
                                         "__ns:=/bench_keep_all"], "bare_read_server_keep_all")
    client = RosClient("dexter_bench_read_load", service_qos=SERVICE_QOS)
    # /diagnostics also carries the other nodes' statuses: only the driver's (others become {}).
    diagnostics = client.collect(DiagnosticArray, "/diagnostics", depth=10,
                                 transform=lambda m: diagnostic_values(m) or {})
    phases = [("driver, keep-all", ["/dexter/read_arm_q", "/dexter/read_arm_c"], "keep-all")]
    if not args.no_bare:
        phases.append(("bare rclpy, default QoS", ["/bench/read_arm_q", "/bench/read_arm_c"], "default"))
        if args.bare_keep_all:
            phases.append(("bare rclpy, keep-all", ["/bench_keep_all/read_arm_q", "/bench_keep_all/read_arm_c"],
                           "keep-all"))
    results = {}
    try:
        suite.wait_ready(client)
        home_arm(client, model.to_user(model.home))
        loop = MoveLoop(client, model)
        generator = RandomMoves(model, seed=args.seed, stop_probability=0.0)
        for name, services, qos in phases:
            results[name] = run_phase(name, services, qos, args, loop, generator, diagnostics)
    finally:
        client.close()
        rclpy.try_shutdown()
        exits = suite.stop()
        for child in bare.values():
            child.stop()

    print(f"\nload average now {os.getloadavg()[0]:.2f}\n")
    rows = []
    for name, (c, moves, seen) in results.items():
        rows.append([name, c.requests, c.answered, c.timeouts, c.late, c.lost, c.failures,
                     f"{c.percentile(50):.2f}", f"{c.percentile(99):.2f}", f"{c.requests / max(c.elapsed_s, 1e-9):.0f}"])
    print(table(["phase", "requests", "answered", f"timeouts >{args.timeout:g}s", "late", "lost", "success:false",
                 "p50 ms", "p99 ms", "req/s"], rows))
    rows = []
    for name, (c, moves, seen) in results.items():
        s = summarize(moves)
        delta, rtf_median, rtf_min = diagnostics_figures(seen)
        rows.append([name, s["moves"], len(s["failures"]), f"{s['joint_error_deg']:.4f}",
                     f"{s['position_error_mm']:.4f}", delta["overruns"], delta["skipped_periods"],
                     delta["watchdog_trips"], delta["read_server_restarts"], f"{rtf_median:.2f}", f"{rtf_min:.2f}"])
    print()
    print(table(["phase", "moves", "move failures", "max joint err deg", "max pos err mm", "overruns", "skipped",
                 "watchdog", "read server restarts", "RTF median", "RTF min"], rows))
    for name, (c, moves, seen) in results.items():
        for message in c.messages:
            print(f"  {name}: success: false: {message}")
        for r in summarize(moves)["failures"]:
            print(f"  {name}: move failed: {r.report()}")

    counts, moves, _ = results[phases[0][0]]
    s = summarize(moves)
    print("\nComparison against the targets (driver phase):")
    print(f"  requests without an answer within {args.timeout:g} s: {counts.timeouts} of {counts.requests}  (target 0)  "
          f"{'PASS' if counts.timeouts == 0 and counts.requests > 0 else 'FAIL'}")
    print(f"  success: false: {counts.failures}  (target 0)  {'PASS' if counts.failures == 0 else 'FAIL'}")
    print(f"  moves within the accuracy (joint goal tolerance, {CARTESIAN_POSITION_MM} mm): "
          f"{s['moves'] - len(s['failures'])} of {s['moves']}  "
          f"{'PASS' if s['moves'] and not s['failures'] else 'FAIL'}")
    print(f"  round trip under load: p50 {counts.percentile(50):.2f} ms, p99 {counts.percentile(99):.2f} ms (reported)")
    if args.mode == "fast":
        print("  (fast mode: a motion runs in lockstep, unpaced; 'overruns' counts only idle steps that fell behind "
              "the fast_idle_rtf pace)")
    bare_name = "bare rclpy, default QoS"
    if bare_name in results:
        b = results[bare_name][0]
        verdict = ("better" if b.timeouts > counts.timeouts else
                   "no worse (the bare service lost none in this run either)" if b.timeouts == counts.timeouts == 0
                   else "WORSE")
        print(f"  against bare rclpy: {counts.timeouts} vs {b.timeouts} timeouts, {counts.lost} vs {b.lost} lost, "
              f"{counts.failures} vs {b.failures} success: false: {verdict}")
    for name, child in [*suite.nodes.items(), *(("bare " + k, v) for k, v in bare.items())]:
        code = exits.get(name, child.returncode)
        if code != 0 or child.problems():
            print(f"  {name} exited {code}; log {child.log.name}:")
            for line in child.problems()[:10]:
                print(f"    {line}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
