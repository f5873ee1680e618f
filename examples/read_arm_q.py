"""Read the measured joint angles of the Dexter arm (service read_arm_q).

    python examples/read_arm_q.py [--ns /dexter]

Prints J0..J7 in degrees (encoder readings). Exit code 1 when the suite does
not answer (start it with `dexter up` or `make run`) or the reading failed.
"""

import argparse
import os
import sys

os.environ.setdefault("ROS_AUTOMATIC_DISCOVERY_RANGE", "LOCALHOST")  # DDS on loopback unless told otherwise

import rclpy  # noqa: E402

from dexter_interfaces.srv import ReadArmQ  # noqa: E402


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--ns", default="/dexter", help="namespace of the arm")
    args = parser.parse_args()
    rclpy.init()
    node = rclpy.create_node("example_read_arm_q")
    try:
        client = node.create_client(ReadArmQ, f"{args.ns}/read_arm_q")
        if not client.wait_for_service(timeout_sec=10.0):
            print(f"{args.ns}/read_arm_q is not offered: start the suite with `dexter up`", file=sys.stderr)
            return 1
        # A read is safe to send again: the answer to the very first call after discovery can be lost.
        for _ in range(3):
            future = client.call_async(ReadArmQ.Request())
            rclpy.spin_until_future_complete(node, future, timeout_sec=3.0)
            if future.done():
                break
            client.remove_pending_request(future)
        else:
            print("read_arm_q did not answer", file=sys.stderr)
            return 1
        response = future.result()
        if not response.success:
            print(f"reading failed: {response.message}", file=sys.stderr)
            return 1
        for i, angle in enumerate(response.q):
            print(f"J{i} {angle:9.4f} deg")
        return 0
    finally:
        node.destroy_node()
        rclpy.try_shutdown()


if __name__ == "__main__":
    sys.exit(main())
