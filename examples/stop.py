"""Stop any motion of the Dexter arm: controlled stop, then hold (service stop, std_srvs/Trigger).

    python examples/stop.py [--ns /dexter]
"""

import argparse
import os
import sys

os.environ.setdefault("ROS_AUTOMATIC_DISCOVERY_RANGE", "LOCALHOST")  # DDS on loopback unless told otherwise

import rclpy  # noqa: E402
from std_srvs.srv import Trigger  # noqa: E402


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--ns", default="/dexter", help="namespace of the arm")
    args = parser.parse_args()
    rclpy.init()
    node = rclpy.create_node("example_stop")
    try:
        client = node.create_client(Trigger, f"{args.ns}/stop")
        if not client.wait_for_service(timeout_sec=10.0):
            print(f"{args.ns}/stop is not offered: start the suite with `dexter up`", file=sys.stderr)
            return 1
        for _ in range(3):  # stopping twice is harmless: send again if the answer is lost
            future = client.call_async(Trigger.Request())
            rclpy.spin_until_future_complete(node, future, timeout_sec=3.0)
            if future.done():
                break
            client.remove_pending_request(future)
        else:
            print("stop did not answer", file=sys.stderr)
            return 1
        print(future.result().message)
        return 0
    finally:
        node.destroy_node()
        rclpy.try_shutdown()


if __name__ == "__main__":
    sys.exit(main())
