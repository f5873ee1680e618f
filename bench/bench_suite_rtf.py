"""Real-time factor of the whole suite through ROS in fast mode (lockstep driver <-> controller).

Starts ``dexter_driver --ros-args -p mode:=fast``, ``dexter_planner`` and
``dexter_controller`` from ``.venv/bin`` as subprocesses (``dexter_testing.suite.Suite``), with
``ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST`` (forced: DDS never leaves
loopback; ``ROS_STATIC_PEERS`` and DDS profile variables are removed from the
environment) and a private ``ROS_DOMAIN_ID`` from 60-80 (the first one, in
random order, on which no ROS node is seen; ``--domain`` to force one).
A client node spinning in a background thread moves the arm home once (the
driver's discovery of the other nodes settles), then calls
``/dexter/move_arm_q`` (``wait: true``) for a few moves and measures, per
move:

- sim time elapsed during the motion: the span of the ``/dexter/joint_states``
  header stamps (sim time in fast mode) received during the call, from the
  motion's start state to its terminal status (the driver pauses the
  simulation while the planner works; after the terminal status the idle
  driver runs on at ``fast_idle_rtf`` until the answer is delivered, which
  is left out of the sim time but stays in the wall time);
- the same from the ``motion_status`` stamps (ACCEPTED -> terminal), as a
  cross-check (``--no-observer``: the only source, no joint_states
  subscription, to see what observing costs);
- wall time of the service call;
- real-time factor = sim time / wall time of the call (target >= 2x); and
  the motion-only factor (stamp span over the receive-time span of those
  joint_states, without the planning and answer latency);
- CPU seconds of each node per sim second (from /proc).

Every process is stopped at the end (SIGINT, then SIGKILL of its own
process group), also on errors and Ctrl-C.

Run: ``.venv/bin/python bench/bench_suite_rtf.py [--quick] [--no-observer] [--domain N]``.
"""

import argparse
import os
import statistics
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))

from _report import table  # noqa: E402

from dexter_testing.client import RosClient, stamp_ns, wait_until  # noqa: E402
from dexter_testing.environment import BENCH_DOMAINS, isolate  # noqa: E402
from dexter_testing.suite import Suite, move_arm_q  # noqa: E402

TARGET_RTF = 2.0

# Joint moves (deg, velocity); every series starts and ends at home.
HOME = [0, 0, 60, 0, 60, 0, 45, 0]
MOVES = [
    ([90, 30, -40, 60, 10, 45, -30, 20], 1.0),
    (HOME, 1.0),
    ([-60, -20, 30, -45, 80, -30, 60, -40], 0.5),
    (HOME, 0.5),
    ([20, 25, 50, 30, 45, -20, 35, 10], 1.0),
    (HOME, 1.0),
]
QUICK_MOVES = [MOVES[0], MOVES[1]]


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--quick", action="store_true", help="two moves instead of six")
    parser.add_argument("--no-observer", action="store_true",
                        help="do not subscribe to joint_states (sim time from motion_status stamps only), "
                             "to see what the observer costs")
    parser.add_argument("--domain", type=int, default=None, help="ROS_DOMAIN_ID to use (default: a free one, 60-80)")
    args = parser.parse_args(argv)
    moves = QUICK_MOVES if args.quick else MOVES
    wall0 = time.perf_counter()

    # This process talks DDS too: the same environment as the nodes, before rclpy starts.
    domain = isolate(BENCH_DOMAINS, domain=args.domain, probe=True)
    import rclpy
    from sensor_msgs.msg import JointState

    from dexter_interfaces.msg import MotionStatus

    suite = None
    client = None
    rows, results, failures = [], [], []
    try:
        t_start = time.monotonic()
        suite = Suite()
        rclpy.init()
        client = RosClient("dexter_bench_rtf_client")
        states = []    # (stamp ns, wall monotonic s)
        if not args.no_observer:
            states = client.collect(JointState, "/dexter/joint_states", depth=100, reliable=False,
                                    transform=lambda m: (stamp_ns(m), time.monotonic()))
        statuses = client.collect(MotionStatus, "/dexter/motion_status", depth=100,
                                  transform=lambda m: (m.motion_id, m.state, stamp_ns(m), m.message))
        suite.wait_ready(client)
        warm_up = move_arm_q(client, HOME, 1.0, discovery_timeout=30.0)
        if not warm_up.success:
            raise RuntimeError(f"the first move (home) failed: {warm_up.message}")
        startup = time.monotonic() - t_start
        print(f"Dexter suite real-time factor benchmark: driver mode fast, ROS_DOMAIN_ID={domain}, "
              f"ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST; suite up and a first move home in {startup:.1f} s wall"
              + ("; no joint_states subscription (--no-observer)" if args.no_observer else ""))
        print()

        nodes = suite.nodes
        cpu_total = {name: 0.0 for name in nodes}
        sim_total = wall_total = 0.0
        for i, (q, velocity) in enumerate(moves):
            n_states0, n_status0 = len(states), len(statuses)
            cpu0 = {name: node.cpu_seconds() for name, node in nodes.items()}
            w0 = time.monotonic()
            response = move_arm_q(client, q, velocity, discovery_timeout=0.0)
            w1 = time.monotonic()
            cpu1 = {name: node.cpu_seconds() for name, node in nodes.items()}
            try:  # the last messages in flight
                wait_until(lambda: any(s[1] >= MotionStatus.SUCCEEDED for s in statuses[n_status0:]), 5.0,
                           what="the terminal status")
            except TimeoutError:
                pass  # reported as nan below
            time.sleep(0.05)
            motion = statuses[n_status0:]
            received = states[n_states0:]
            wall = w1 - w0
            accepted = [s for s in motion if s[1] == MotionStatus.ACCEPTED]
            terminal = [s for s in motion if s[1] >= MotionStatus.SUCCEEDED]
            sim_st = ((terminal[-1][2] - accepted[0][2]) * 1e-9) if accepted and terminal else float("nan")
            planned = float("nan")
            if accepted and accepted[0][3].startswith("trajectory of "):
                planned = float(accepted[0][3].split()[2])
            # The motion's joint_states: stamped from the request (the driver publishes the start state again
            # when the controller accepts) to the terminal status; after it the idle driver runs on at
            # fast_idle_rtf until the answer is delivered (that wall time stays in the call).
            start_ns = accepted[0][2] if accepted else -1
            end_ns = terminal[-1][2] if terminal else 1 << 62
            window = [st for st in received if st[1] <= w1 and start_ns <= st[0] <= end_ns]
            sim_js = (window[-1][0] - window[0][0]) * 1e-9 if len(window) >= 2 else float("nan")
            motion_rtf = float("nan")
            if len(window) >= 2 and window[-1][1] > window[0][1]:
                motion_rtf = (window[-1][0] - window[0][0]) * 1e-9 / (window[-1][1] - window[0][1])
            if args.no_observer:
                sim_js = sim_st
            rtf = sim_js / wall
            if response.success:
                sim_total += sim_js
                wall_total += wall
                for name in cpu_total:
                    cpu_total[name] += cpu1[name] - cpu0[name]
            results.append(dict(rtf=rtf, motion_rtf=motion_rtf, ok=response.success))
            if not response.success:
                failures.append(f"move {i + 1}: {response.message}")
            rows.append([i + 1, "[" + " ".join(f"{v:g}" for v in q) + "]", f"{velocity:.1f}",
                         "ok" if response.success else "FAILED", f"{planned:.3f}", f"{sim_js:.3f}", f"{sim_st:.3f}",
                         f"{wall:.3f}", f"{rtf:.2f}", f"{motion_rtf:.2f}", len(window)])

        source = "status, no observer" if args.no_observer else "joint_states"
        print(table(["#", "goal q deg", "vel", "result", "planned s", f"sim s ({source})", "sim s (status)",
                     "wall s (call)", "RTF", "RTF motion only", "states rx"], rows, "ll" + "r" * 9))
        for f in failures:
            print(f"  ! {f}")
        print()
        rtfs = [r["rtf"] for r in results if r["ok"]]
        motion = [r["motion_rtf"] for r in results if r["ok"]]
        median = statistics.median(rtfs) if rtfs else float("nan")
        print(table(["figure", "median", "min", "max", "target", "verdict"], [
            ["real-time factor during motions (sim s / wall s of the call)", f"{median:.2f}",
             f"{min(rtfs):.2f}" if rtfs else "-", f"{max(rtfs):.2f}" if rtfs else "-", f">= {TARGET_RTF:.0f}x",
             "PASS" if rtfs and median >= TARGET_RTF and not failures else "FAIL"],
            ["motion-only RTF (joint_states stamp span / receive span)",
             f"{statistics.median(motion):.2f}" if motion else "-", f"{min(motion):.2f}" if motion else "-",
             f"{max(motion):.2f}" if motion else "-", "-", ""],
        ]))
        print(f"(verdict on the median; {sum(r >= TARGET_RTF for r in rtfs)}/{len(rtfs)} moves individually "
              f">= {TARGET_RTF:.0f}x; machine: {os.cpu_count()} CPUs, load average "
              f"{' '.join(f'{v:.2f}' for v in os.getloadavg())} at the end)")
        if sim_total > 0:
            print()
            print(table(["node", "CPU s per sim s", "CPU s per wall s of the calls"],
                        [[name, f"{cpu / sim_total:.3f}", f"{cpu / wall_total:.3f}"]
                         for name, cpu in cpu_total.items()]))
    except BaseException:
        for name, node in (suite.nodes.items() if suite is not None else ()):
            out = node.output().strip()
            if out:
                print(f"--- {name} log:\n{out[-3000:]}", file=sys.stderr)
        raise
    finally:
        if client is not None:
            client.close()
        if rclpy.ok():
            rclpy.shutdown()
        if suite is not None:
            codes = suite.stop()
            print("\nshutdown: " + "; ".join(f"{name} exit {code} ({suite.nodes[name].stopped_by})"
                                             for name, code in codes.items()))
        print(f"benchmark wall time {time.perf_counter() - wall0:.1f} s")
    return 0 if not failures else 1


if __name__ == "__main__":
    sys.exit(main())
