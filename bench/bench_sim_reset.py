"""bench_sim_reset: wall time of a reset through /dexter/reset_simulation against a restart of the suite.

For each transmission one fast-mode suite is started (its start-up, from the processes' launch to the
first answered read and the planner's and controller's subscriptions, is the restart figure); then, with
the arm moved away from home before the first, ``--resets`` resets of each scope (SCOPE_ALL: time and state;
SCOPE_STATE: the arm alone), each timed from the call to its answer at the client (the answer comes once
the servo loop has put the arm back and published the state it leaves). Target: median <= 50 ms, against
about 4 s for a restart of the three processes.

Usage: ``.venv/bin/python bench/bench_sim_reset.py [--resets 20]``.
"""

import argparse
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from _report import machine_line, pct, table  # noqa: E402

from dexter_testing.environment import BENCH_DOMAINS, isolate  # noqa: E402

TARGET_MS = 50.0
SCOPES = (("SCOPE_ALL", 255), ("SCOPE_STATE", 2))
#: Where the arm is sent before the resets (deg): a reset returns it from there.
AWAY_DEG = [20, 10, 50, 10, 40, 0, 30, 0]


def measure(transmission, resets):
    """Start-up s of one suite on ``transmission``, and the reset wall times (ms) of each scope."""
    from simulation_interfaces.msg import Result
    from simulation_interfaces.srv import ResetSimulation

    from dexter_testing.client import RosClient
    from dexter_testing.suite import Suite, move_arm_q

    started = time.perf_counter()
    suite = Suite(driver_params={"transmission": transmission})
    client = RosClient(f"bench_sim_reset_{transmission}")
    try:
        suite.wait_ready(client)
        startup_s = time.perf_counter() - started
        times = {}
        for name, scope in SCOPES:
            request = ResetSimulation.Request(scope=scope)
            assert move_arm_q(client, AWAY_DEG).success
            samples = []
            for _ in range(resets):
                response, wall_s = client.timed_call(ResetSimulation, "/dexter/reset_simulation", request,
                                                     timeout=30.0)
                assert response.result.result == Result.RESULT_OK, response.result.error_message
                samples.append(1000.0 * wall_s)
            times[name] = samples
        return startup_s, times
    finally:
        client.close()
        suite.stop()


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--resets", type=int, default=20, help="timed resets per scope and transmission (20)")
    parser.add_argument("--domain", type=int, default=None, help="ROS domain id (default: a free one)")
    args = parser.parse_args()
    isolate(BENCH_DOMAINS, domain=args.domain, probe=True)

    import rclpy

    rclpy.init()
    print("bench_sim_reset: wall time per reset_simulation call against a restart of the suite")
    print(machine_line())
    rows, worst = [], 0.0
    try:
        for transmission in ("rigid", "cable"):
            startup_s, times = measure(transmission, args.resets)
            for name, samples in times.items():
                median = pct(samples, 50)
                worst = max(worst, median)
                rows.append([transmission, name, len(samples), f"{median:.1f}", f"{pct(samples, 90):.1f}",
                             f"{max(samples):.1f}", f"{startup_s:.2f}", f"{1000.0 * startup_s / median:.0f}x"])
    finally:
        rclpy.try_shutdown()
    print(table(["transmission", "scope", "resets", "median ms", "p90 ms", "max ms", "restart s",
                 "restart / reset"], rows))
    print(f"target: median <= {TARGET_MS:.0f} ms per reset: {'met' if worst <= TARGET_MS else 'MISSED'} "
          f"(worst median {worst:.1f} ms); machine load at the end {machine_line().rsplit('load ', 1)[1]}")
    return 0 if worst <= TARGET_MS else 1


if __name__ == "__main__":
    sys.exit(main())
