"""Round trip of ``read_arm_q`` on the running driver against a bare rclpy service, in the same run.

- driver: ``dexter_driver --ros-args -p mode:=realtime`` (the default: the servo loop holds the
  arm at 1 kHz; ``--mode fast`` runs it at ``fast_idle_rtf``). Its read services are answered by
  the driver's read-server process from shared memory (``read_server:=process``, the default);
  ``--read-server node`` measures the services of the driver node itself instead;
- bare: a separate ``python -c`` process with a plain rclpy node serving
  ``dexter_interfaces/srv/ReadArmQ`` on ``/bench/read_arm_q`` (SingleThreadedExecutor, rclpy's
  default service QoS; ``--keep-all`` after the code: ``SERVICE_QOS``), answering the same response
  (8 joint angles, success, a message of the same length); ``/bench/read_arm_c`` likewise, for
  ``bench_read_load.py``.

The client spins its executor in a background thread and waits on each
future with a threading.Event (add_done_callback); never
spin_until_future_complete. Calls are made one at a time, in alternating blocks
(driver block, bare block, ...) so that both see the same machine load;
round trip = ``call_async`` to the done callback, ``time.perf_counter``.

Targets: p50(driver) / p50(bare) <= 1.3, p99(driver) <= 2 ms.

Usage::

    .venv/bin/python bench/bench_read_latency.py [--quick] [--calls 2000] [--block 100]
"""

from __future__ import annotations

import argparse
import os
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))

import numpy as np  # noqa: E402
from _report import machine_line, pct, table  # noqa: E402

from dexter_testing.client import RosClient  # noqa: E402
from dexter_testing.environment import BENCH_DOMAINS, isolate, other_nodes  # noqa: E402
from dexter_testing.processes import ChildProcess, NodeProcess  # noqa: E402

TARGET_RATIO = 1.3
TARGET_P99_MS = 2.0

BARE_SERVER = r"""
import sys
import rclpy
from rclpy.executors import ExternalShutdownException, SingleThreadedExecutor
from rclpy.qos import qos_profile_services_default
from dexter_interfaces.srv import ReadArmC, ReadArmQ

Q = [0.0, 0.0, 60.0, 0.0, 60.0, 0.0, 45.0, 0.0]
P = [346.0, -520.0, 280.0, 12.0, 95.0, -30.0]
MESSAGE = "encoder reading at t = 123.456 s"
QOS = qos_profile_services_default
if "--keep-all" in sys.argv:
    from dexter_common.topics import SERVICE_QOS as QOS

def read_arm_q(request, response):
    response.q = list(Q)
    response.success = True
    response.message = MESSAGE
    return response

def read_arm_c(request, response):
    response.p = list(P)
    response.elbow = 30.0
    response.success = True
    response.message = MESSAGE
    return response

rclpy.init()
node = rclpy.create_node("bare_read_server", namespace="bench")
node.create_service(ReadArmQ, "read_arm_q", read_arm_q, qos_profile=QOS)
node.create_service(ReadArmC, "read_arm_c", read_arm_c, qos_profile=QOS)
executor = SingleThreadedExecutor()
executor.add_node(node)
try:
    executor.spin()
except (KeyboardInterrupt, ExternalShutdownException):
    pass
finally:
    node.destroy_node()
    rclpy.try_shutdown()
"""


def summary(ms):
    a = np.asarray(ms)
    return {"n": a.size, "p50": pct(a, 50), "p90": pct(a, 90), "p99": pct(a, 99),
            "max": float(a.max()), "mean": float(a.mean())}


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--quick", action="store_true", help="shorter run (500 calls each)")
    parser.add_argument("--calls", type=int, default=None, help="timed calls per server (2000)")
    parser.add_argument("--block", type=int, default=100, help="calls per alternating block (100)")
    parser.add_argument("--mode", choices=("realtime", "fast"), default="realtime",
                        help="driver mode (default realtime, the driver's own default)")
    parser.add_argument("--read-server", choices=("process", "node"), default="process",
                        help="driver read_server parameter (default process, the driver's own default)")
    parser.add_argument("--idle-rtf", type=float, default=None,
                        help="driver fast_idle_rtf (default: the driver's own default)")
    parser.add_argument("--domain", type=int, default=None, help="ROS_DOMAIN_ID (60-80; default: a free one)")
    args = parser.parse_args()
    calls = args.calls or (500 if args.quick else 2000)
    block = max(1, min(args.block, calls))
    domain = isolate(BENCH_DOMAINS, domain=args.domain, probe=True)

    import rclpy

    from dexter_interfaces.srv import ReadArmQ
    from dexter_model import RobotModel

    model = RobotModel.from_yaml("dexter")
    home_deg = model.to_user(model.home)

    rclpy.init()
    client = RosClient("dexter_bench_latency")
    print(f"bench_read_latency: read_arm_q round trip, driver ({args.mode} mode) vs a bare rclpy service")
    print(machine_line())
    others = other_nodes(client.node, settle_s=1.0)
    print(f"ROS_DOMAIN_ID {domain}, discovery LOCALHOST; {calls} calls each in alternating blocks of {block}"
          + (f"; WARNING other nodes in the domain: {others}" if others else ""))
    params = {"mode": args.mode, "read_server": args.read_server}
    print(f"driver read_server:={args.read_server}")
    if args.idle_rtf is not None:
        params["fast_idle_rtf"] = args.idle_rtf
        print(f"driver fast_idle_rtf {args.idle_rtf:g} (not the default)")
    driver = NodeProcess("dexter_driver", params)
    bare = ChildProcess.python(BARE_SERVER, "bare_read_server")
    times = {"driver": [], "bare": []}
    checks = {"driver": 0, "bare": 0}
    try:
        services = {"driver": "/dexter/read_arm_q", "bare": "/bench/read_arm_q"}
        for name in services.values():
            client.service(ReadArmQ, name, timeout=60.0)
        first = client.call_until_answered(ReadArmQ, services["driver"])
        if not first.success or np.abs(np.asarray(first.q) - home_deg).max() > 0.05:
            print(f"  WARNING: unexpected driver answer {first}")
        for name in services.values():  # warm-up
            for _ in range(100):
                client.call(ReadArmQ, name, ReadArmQ.Request())
        time.sleep(0.5)
        t0 = time.perf_counter()
        done = 0
        while done < calls:
            n = min(block, calls - done)
            for name in ("driver", "bare"):
                for _ in range(n):
                    response, dt = client.timed_call(ReadArmQ, services[name], ReadArmQ.Request(), timeout=10.0)
                    times[name].append(1e3 * dt)
                    checks[name] += bool(response.success) and len(response.q) == 8
            done += n
        elapsed = time.perf_counter() - t0
    finally:
        client.close()
        rclpy.try_shutdown()
        exits = {"driver": driver.stop(), "bare": bare.stop()}

    s = {name: summary(v) for name, v in times.items()}
    print(f"\n{2 * calls} calls in {elapsed:.1f} s (load average now {os.getloadavg()[0]:.2f})\n")
    rows = [[name, s[name]["n"], f"{s[name]['p50']:.3f}", f"{s[name]['p90']:.3f}", f"{s[name]['p99']:.3f}",
             f"{s[name]['max']:.2f}", f"{s[name]['mean']:.3f}", checks[name]] for name in ("driver", "bare")]
    print(table(["server", "calls", "p50 ms", "p90 ms", "p99 ms", "max ms", "mean ms", "ok answers"], rows))

    # Per-block medians show whether one side was hit by a load burst.
    def block_medians(v):
        return [float(np.median(v[i:i + block])) for i in range(0, len(v), block)]

    bd, bb = block_medians(times["driver"]), block_medians(times["bare"])
    ratios = [d / b for d, b in zip(bd, bb)]
    print(f"\nper-block p50 ratio driver/bare: median {np.median(ratios):.2f}, range {min(ratios):.2f}-{max(ratios):.2f}"
          f" over {len(ratios)} block pairs")
    ratio = s["driver"]["p50"] / s["bare"]["p50"]
    print("\nComparison against the targets:")
    print(f"  p50 driver / p50 bare = {s['driver']['p50']:.3f} / {s['bare']['p50']:.3f} = {ratio:.2f}  "
          f"(target <= {TARGET_RATIO})  {'PASS' if ratio <= TARGET_RATIO else 'FAIL'}")
    print(f"  p99 driver = {s['driver']['p99']:.3f} ms  (target <= {TARGET_P99_MS} ms)  "
          f"{'PASS' if s['driver']['p99'] <= TARGET_P99_MS else 'FAIL'}")
    print(f"  (p99 bare = {s['bare']['p99']:.3f} ms, p99 ratio {s['driver']['p99'] / s['bare']['p99']:.2f})")
    for name, child in (("driver", driver), ("bare", bare)):
        if exits[name] != 0 or child.problems():
            print(f"  {name} exited {exits[name]}; log {child.log.name}:")
            for line in child.problems()[:10]:
                print(f"    {line}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
