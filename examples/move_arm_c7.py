"""Move the Dexter end effector on a straight line while J0 goes to a given angle (service move_arm_c7).

    python examples/move_arm_c7.py [x y z phi theta psi] [--elbow 90] [--j0 10] [--velocity 0.5] [--ns /dexter]

Pose in mm and Z-Y-Z degrees, elbow and j0 in degrees. J0 is driven to ``j0``
with the path's time law; the inverse kinematics runs on J1..J7. A ``j0``
outside J0's limits [-175, 175] deg is refused and nothing moves.
"""

import argparse
import os
import sys

os.environ.setdefault("ROS_AUTOMATIC_DISCOVERY_RANGE", "LOCALHOST")  # DDS on loopback unless told otherwise

import rclpy  # noqa: E402

from dexter_interfaces.srv import MoveArmC7  # noqa: E402

GOAL = [529.0, -581.5, 0.0, 75.0, 90.0, 90.0]  # the home pose's end effector


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("p", nargs="*", type=float, default=GOAL, help="goal x y z (mm) phi theta psi (deg)")
    parser.add_argument("--elbow", type=float, default=90.0, help="goal elbow angle, deg")
    parser.add_argument("--j0", type=float, default=10.0, help="final J0 angle, deg")
    parser.add_argument("--velocity", type=float, default=0.5, help="ratio of the maximum Cartesian speed, (0, 1]")
    parser.add_argument("--ns", default="/dexter", help="namespace of the arm")
    args = parser.parse_args()
    if len(args.p) != 6:
        parser.error(f"give 6 numbers x y z (mm) phi theta psi (deg), got {len(args.p)}")
    rclpy.init()
    node = rclpy.create_node("example_move_arm_c7")
    try:
        client = node.create_client(MoveArmC7, f"{args.ns}/move_arm_c7")
        if not client.wait_for_service(timeout_sec=10.0):
            print(f"{args.ns}/move_arm_c7 is not offered: start the suite with `dexter up`", file=sys.stderr)
            return 1
        request = MoveArmC7.Request(p=args.p, elbow=args.elbow, j0=args.j0, velocity=args.velocity, wait=True)
        future = client.call_async(request)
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
