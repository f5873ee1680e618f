"""Read the measured end-effector pose and elbow angle of the Dexter arm (service read_arm_c).

    python examples/read_arm_c.py [--ns /dexter]

Prints [x y z] in mm, the Z-Y-Z Euler angles [phi theta psi] in degrees and the
elbow angle in degrees (forward kinematics of the encoder readings).
"""

import argparse
import os
import sys

os.environ.setdefault("ROS_AUTOMATIC_DISCOVERY_RANGE", "LOCALHOST")  # DDS on loopback unless told otherwise

import rclpy  # noqa: E402

from dexter_interfaces.srv import ReadArmC  # noqa: E402


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--ns", default="/dexter", help="namespace of the arm")
    args = parser.parse_args()
    rclpy.init()
    node = rclpy.create_node("example_read_arm_c")
    try:
        client = node.create_client(ReadArmC, f"{args.ns}/read_arm_c")
        if not client.wait_for_service(timeout_sec=10.0):
            print(f"{args.ns}/read_arm_c is not offered: start the suite with `dexter up`", file=sys.stderr)
            return 1
        for _ in range(3):  # a read may be sent again if its answer is lost
            future = client.call_async(ReadArmC.Request())
            rclpy.spin_until_future_complete(node, future, timeout_sec=3.0)
            if future.done():
                break
            client.remove_pending_request(future)
        else:
            print("read_arm_c did not answer", file=sys.stderr)
            return 1
        response = future.result()
        if not response.success:
            print(f"reading failed: {response.message}", file=sys.stderr)
            return 1
        x, y, z, phi, theta, psi = response.p
        print(f"position  x {x:.3f}  y {y:.3f}  z {z:.3f} mm")
        print(f"ZYZ Euler phi {phi:.3f}  theta {theta:.3f}  psi {psi:.3f} deg")
        print(f"elbow     {response.elbow:.3f} deg")
        return 0
    finally:
        node.destroy_node()
        rclpy.try_shutdown()


if __name__ == "__main__":
    sys.exit(main())
