"""Real-time factor of the driver alone in fast mode (holding, state published at 250 Hz of sim time).

The driver is started from its console script as a subprocess::

    dexter_driver --ros-args -p mode:=fast -p fast_idle_rtf:=-1.0

(unpaced while idle). A client node in this process (executor spun in a
background thread) measures sim-time advance per wall second over 1-s
windows from the stamps it receives, and records the driver's own
``/diagnostics`` (``real_time_factor``, ``loop_cpu_us_per_step``: 1 Hz of
wall time). Three runs, each with a fresh driver:

- ``/clock`` subscriber: QoS of rclpy's use_sim_time clock (best effort, depth 1);
- ``joint_states`` subscriber: QoS of the controller (reliable, depth 1);
- no subscriber: the RTF from ``/diagnostics`` only.

The measured RTF per window is ``d stamp / d receive time`` of the last message
received before each 1-s tick (robust to dropped messages); the table gives
the median window (target >= 10x) and how many messages per second arrived
of the ``250 x RTF`` published.

Usage::

    .venv/bin/python bench/bench_driver_rtf.py [--quick] [--windows 8]
"""

from __future__ import annotations

import argparse
import sys
import threading
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))

import numpy as np  # noqa: E402
from _report import machine_line, table  # noqa: E402

from dexter_testing.client import RosClient, diagnostic_values, wait_until  # noqa: E402
from dexter_testing.environment import BENCH_DOMAINS, isolate, other_nodes  # noqa: E402
from dexter_testing.processes import NodeProcess  # noqa: E402

TARGET_RTF = 10.0
STATE_RATE_HZ = 250.0


class StampProbe:
    """Keeps the last (receive wall time, stamp) and a message count."""

    def __init__(self, get_stamp):
        self._get_stamp = get_stamp
        self._lock = threading.Lock()
        self.last = None
        self.count = 0

    def __call__(self, msg):
        now = time.perf_counter()
        s = self._get_stamp(msg)
        with self._lock:
            self.last = (now, s.sec + 1e-9 * s.nanosec)
            self.count += 1

    def snapshot(self):
        with self._lock:
            return self.last, self.count


def run(client, label, topic, windows, warmup):
    """One driver run; returns a dict of figures."""
    from diagnostic_msgs.msg import DiagnosticArray
    from rclpy.qos import QoSProfile, ReliabilityPolicy
    from rosgraph_msgs.msg import Clock
    from sensor_msgs.msg import JointState

    diagnostics = []
    diag_lock = threading.Lock()

    def on_diag(msg):
        values = diagnostic_values(msg)
        if values is not None:
            with diag_lock:
                diagnostics.append((time.perf_counter(), values))

    node = client.node
    subs = [node.create_subscription(DiagnosticArray, "/diagnostics", on_diag, 10)]
    probe = None
    if topic == "/clock":
        probe = StampProbe(lambda m: m.clock)
        subs.append(node.create_subscription(Clock, "/clock", probe,
                                             QoSProfile(depth=1, reliability=ReliabilityPolicy.BEST_EFFORT)))
    elif topic == "/dexter/joint_states":
        probe = StampProbe(lambda m: m.header.stamp)
        subs.append(node.create_subscription(JointState, topic, probe, 1))

    driver = NodeProcess("dexter_driver", {"mode": "fast", "fast_idle_rtf": -1.0})
    result = {"label": label}
    try:
        wait_until(lambda: bool(diagnostics) or not driver.alive(), 60, what="first /diagnostics")
        if not driver.alive():
            raise RuntimeError(f"driver exited:\n{driver.output()}")
        if probe is not None:
            wait_until(lambda: probe.snapshot()[0] is not None, 30, what=f"first {topic}")
        time.sleep(warmup)
        t_start = time.perf_counter()
        ticks = []
        for _ in range(windows + 1):
            ticks.append(probe.snapshot() if probe is not None else None)
            time.sleep(1.0)
        t_end = time.perf_counter()
        if probe is not None:
            rtf, rates = [], []
            for (a, ca), (b, cb) in zip(ticks, ticks[1:]):
                rtf.append((b[1] - a[1]) / (b[0] - a[0]))
                rates.append((cb - ca) / (b[0] - a[0]))
            result["rtf"] = rtf
            result["received_per_s"] = rates
        with diag_lock:
            window = [v for t, v in diagnostics if t_start < t <= t_end + 0.5]
        result["diag_rtf"] = [float(v["real_time_factor"]) for v in window]
        result["diag_cpu"] = [float(v["loop_cpu_us_per_step"]) for v in window]
        result["diag_steps"] = [float(v["achieved_steps_per_wall_second"]) for v in window]
        result["diag_last"] = window[-1] if window else {}
    finally:
        for sub in subs:
            node.destroy_subscription(sub)
        result["exit"] = driver.stop()
        result["problems"] = driver.problems()
        result["log"] = driver.log.name
    return result


def med(values):
    return float(np.median(values)) if len(values) else float("nan")


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--quick", action="store_true", help="shorter run (4 windows per run)")
    parser.add_argument("--windows", type=int, default=None, help="1-s windows per run (8)")
    parser.add_argument("--domain", type=int, default=None, help="ROS_DOMAIN_ID (60-80; default: a free one)")
    args = parser.parse_args()
    windows = args.windows or (4 if args.quick else 8)
    warmup = 1.0 if args.quick else 2.0
    domain = isolate(BENCH_DOMAINS, domain=args.domain, probe=True)

    import rclpy

    rclpy.init()
    client = RosClient("dexter_bench_rtf")
    print("bench_driver_rtf: real-time factor of dexter_driver alone, fast mode, fast_idle_rtf -1 (unpaced), holding")
    print(machine_line())
    others = other_nodes(client.node, settle_s=1.0)
    print(f"ROS_DOMAIN_ID {domain}, discovery LOCALHOST; {windows} x 1 s windows per run after {warmup:.0f} s warm-up"
          + (f"; WARNING other nodes in the domain: {others}" if others else ""))
    print()
    runs = []
    try:
        for label, topic in (("/clock subscriber", "/clock"), ("joint_states subscriber", "/dexter/joint_states"),
                             ("no subscriber", None)):
            runs.append(run(client, label, topic, windows, warmup))
    finally:
        client.close()
        rclpy.try_shutdown()

    rows = []
    for r in runs:
        rtf = r.get("rtf", [])
        received = r.get("received_per_s", [])
        measured = med(rtf)
        rows.append([
            r["label"],
            f"{measured:.2f}" if rtf else "-",
            f"{min(rtf):.2f}-{max(rtf):.2f}" if rtf else "-",
            f"{med(received):.0f} / {STATE_RATE_HZ * measured:.0f}" if rtf else "-",
            f"{med(r['diag_rtf']):.2f}",
            f"{min(r['diag_rtf']):.2f}-{max(r['diag_rtf']):.2f}" if r["diag_rtf"] else "-",
            f"{med(r['diag_steps']):.0f}",
            f"{med(r['diag_cpu']):.1f}",
            len(r["diag_rtf"]),
        ])
    print(table(["run", "RTF measured (median)", "range", "msgs/s received / published",
                      "diag real_time_factor (median)", "range", "diag steps/s", "diag loop_cpu_us_per_step",
                      "diag msgs"], rows))
    print("\nPer-window values:")
    for r in runs:
        if r.get("rtf"):
            print(f"  {r['label']:24s} measured RTF: " + ", ".join(f"{v:.2f}" for v in r["rtf"]))
        print(f"  {r['label']:24s} diag RTF:     " + ", ".join(f"{v:.2f}" for v in r["diag_rtf"]))
        print(f"  {r['label']:24s} diag us/step: " + ", ".join(f"{v:.1f}" for v in r["diag_cpu"]))

    print("\nLast /diagnostics of each run:")
    for r in runs:
        d = r["diag_last"]
        keys = ("sim_time_s", "overruns", "skipped_periods", "watchdog_trips", "refused_commands")
        print(f"  {r['label']:24s} " + ", ".join(f"{k}={d.get(k, '?')}" for k in keys))

    print(f"\nComparison against the target (RTF >= {TARGET_RTF:.0f}x, median window):")
    for r in runs:
        value = med(r["rtf"]) if r.get("rtf") else med(r["diag_rtf"])
        source = "measured from stamps" if r.get("rtf") else "from /diagnostics"
        print(f"  {r['label']:24s} {value:6.2f}x ({source})  {'PASS' if value >= TARGET_RTF else 'FAIL'}")
    print(f"\nload average at the end: {' '.join(f'{v:.2f}' for v in __import__('os').getloadavg())}")
    for r in runs:
        if r["exit"] != 0 or r["problems"]:
            print(f"  driver of '{r['label']}' exited {r['exit']}; log {r['log']}:")
            for line in r["problems"][:10]:
                print(f"    {line}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
