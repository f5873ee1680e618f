"""Move the Dexter arm in joint space and wait for the end of the motion (service move_arm_q).

    python examples/move_arm_q.py [J0 .. J7 in deg] [--velocity 0.5] [--ns /dexter]

The call answers when the motion has ended (``wait`` true): success and the
measured joints, or the reason (a target outside the joint limits, velocity
outside (0, 1], planner or controller not running, ...) and the arm did not move.
"""

import argparse
import os
import sys

os.environ.setdefault("ROS_AUTOMATIC_DISCOVERY_RANGE", "LOCALHOST")  # DDS on loopback unless told otherwise

import rclpy  # noqa: E402

from dexter_interfaces.srv import MoveArmQ  # noqa: E402

HOME_DEG = [0.0, 0.0, 60.0, 0.0, 60.0, 0.0, 45.0, 0.0]


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("q", nargs="*", type=float, default=HOME_DEG, help="goal J0..J7, degrees (default: home)")
    parser.add_argument("--velocity", type=float, default=0.5, help="ratio of the maximum joint speeds, (0, 1]")
    parser.add_argument("--ns", default="/dexter", help="namespace of the arm")
    args = parser.parse_args()
    if len(args.q) != 8:
        parser.error(f"give 8 joint angles (J0..J7, deg), got {len(args.q)}")
    rclpy.init()
    node = rclpy.create_node("example_move_arm_q")
    try:
        client = node.create_client(MoveArmQ, f"{args.ns}/move_arm_q")
        if not client.wait_for_service(timeout_sec=10.0):
            print(f"{args.ns}/move_arm_q is not offered: start the suite with `dexter up`", file=sys.stderr)
            return 1
        request = MoveArmQ.Request(q=args.q, velocity=args.velocity, wait=True)
        future = client.call_async(request)
        # A move is never sent twice: wait long enough for the whole motion.
        rclpy.spin_until_future_complete(node, future, timeout_sec=120.0)
        if not future.done():
            print("no answer within 120 s", file=sys.stderr)
            return 1
        response = future.result()
        if not response.success:
            print(f"move refused or failed: {response.message}", file=sys.stderr)
            return 1
        print(response.message)
        print("q [deg] " + " ".join(f"{v:.3f}" for v in response.q))
        return 0
    finally:
        node.destroy_node()
        rclpy.try_shutdown()


if __name__ == "__main__":
    sys.exit(main())
