"""Client of the two-host test, run inside the second network namespace (see test_multi_host.py).

Waits for the driver on the other host, makes a ``move_arm_c`` and times
``read_arm_q`` round trips; prints one JSON line with the outcome and exits.
Not a test module itself.
"""

import json
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).parent))

READS = 50


def main():
    import numpy as np
    import rclpy

    from dexter_interfaces.srv import MoveArmC, ReadArmC, ReadArmQ
    from dexter_testing.client import RosClient, wait_until

    rclpy.init()
    client = RosClient("multi_host_client")
    out = {}
    started = time.monotonic()
    try:
        first = client.call_until_answered(ReadArmQ, "/dexter/read_arm_q", timeout=120.0)
        out["discovery_s"] = time.monotonic() - started
        out["first_read_success"] = first.success
        wait_until(lambda: client.node.count_subscribers("/dexter/motion_request") > 0, 60, what="planner")
        pose = client.call(ReadArmC, "/dexter/read_arm_c")
        goal = np.array(pose.p) + [-40.0, -30.0, 60.0, 0.0, 0.0, 0.0]
        request = MoveArmC.Request(p=goal.tolist(), elbow=pose.elbow, velocity=1.0, wait=True)
        deadline = time.monotonic() + 60.0
        while True:  # the driver discovers the planner and controller across the link in its own time
            response = client.call(MoveArmC, "/dexter/move_arm_c", request, timeout=120.0)
            if "not running" not in response.message or time.monotonic() > deadline:
                break
            time.sleep(0.5)
        out["move_success"], out["move_message"] = response.success, response.message
        final = client.call(ReadArmC, "/dexter/read_arm_c")
        out["position_error_mm"] = float(np.linalg.norm(np.array(final.p[:3]) - goal[:3]))
        round_trips = []
        for _ in range(READS):
            t0 = time.perf_counter()
            reply = client.call(ReadArmQ, "/dexter/read_arm_q")
            round_trips.append(1000.0 * (time.perf_counter() - t0))
            assert reply.success
        out["read_ms"] = {"p50": float(np.median(round_trips)), "p90": float(np.percentile(round_trips, 90)),
                          "max": float(max(round_trips)), "count": READS}
    except Exception as error:  # noqa: BLE001 - reported to the test, which fails with it
        out["error"] = (f"{type(error).__name__}: {error} (after {time.monotonic() - started:.1f} s; "
                        f"context ok: {client.node.context.ok()})")
    finally:
        client.close()
        rclpy.try_shutdown()
    print(json.dumps(out), flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
