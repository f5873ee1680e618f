"""Move the Dexter arm through the MoveArm action: feedback while it moves, cancel = controlled stop.

    python examples/move_arm_action.py [J0 .. J7 in deg] [--velocity 0.5] [--cancel-at 0.5] [--ns /dexter]

Feedback (about 10 per second of simulated time): progress 0..1, planned
simulated time left in s, measured joints in deg, tracking error in deg. The
result carries an error code (MoveArm.Result.SUCCESS, ERROR_INVALID_GOAL,
ERROR_BUSY, ...), a message, the final joints and errors. ``--cancel-at P``
cancels the goal once the progress passes P: the arm stops and holds.
"""

import argparse
import os
import sys

os.environ.setdefault("ROS_AUTOMATIC_DISCOVERY_RANGE", "LOCALHOST")  # DDS on loopback unless told otherwise

import rclpy  # noqa: E402
from rclpy.action import ActionClient  # noqa: E402

from dexter_interfaces.action import MoveArm  # noqa: E402

TARGET_DEG = [20.0, 10.0, 50.0, 10.0, 40.0, 0.0, 30.0, 0.0]
ERRORS = {getattr(MoveArm.Result, n): n for n in dir(MoveArm.Result) if n == "SUCCESS" or n.startswith("ERROR_")}


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("q", nargs="*", type=float, default=TARGET_DEG, help="goal J0..J7, degrees")
    parser.add_argument("--velocity", type=float, default=0.5, help="ratio of the maximum joint speeds, (0, 1]")
    parser.add_argument("--cancel-at", type=float, default=None, metavar="P", help="cancel once progress > P")
    parser.add_argument("--ns", default="/dexter", help="namespace of the arm")
    args = parser.parse_args()
    rclpy.init()
    node = rclpy.create_node("example_move_arm_action")
    try:
        action = ActionClient(node, MoveArm, f"{args.ns}/move_arm")
        if not action.wait_for_server(timeout_sec=10.0):
            print(f"{args.ns}/move_arm is not offered: start the suite with `dexter up`", file=sys.stderr)
            return 1
        state = {"handle": None, "canceling": False}

        def on_feedback(message):
            f = message.feedback
            worst = max(abs(e) for e in f.tracking_error)
            print(f"{100 * f.progress:5.1f} %  {f.time_remaining:5.2f} s left (sim)  J0 {f.q[0]:8.3f} deg  "
                  f"tracking error {worst:.4f} deg", flush=True)
            if args.cancel_at is not None and f.progress > args.cancel_at and not state["canceling"]:
                state["canceling"] = True
                state["handle"].cancel_goal_async()

        goal = MoveArm.Goal(mode=MoveArm.Goal.MODE_Q, target=args.q, velocity=args.velocity)
        sent = action.send_goal_async(goal, feedback_callback=on_feedback)
        rclpy.spin_until_future_complete(node, sent, timeout_sec=30.0)
        if not sent.done() or not sent.result().accepted:
            print("the goal was not accepted", file=sys.stderr)
            return 1
        state["handle"] = sent.result()
        result_future = state["handle"].get_result_async()
        rclpy.spin_until_future_complete(node, result_future, timeout_sec=120.0)
        if not result_future.done():
            print("no result within 120 s", file=sys.stderr)
            return 1
        result = result_future.result().result
        print(f"{ERRORS.get(result.error_code, result.error_code)}: {result.message}")
        print("q [deg] " + " ".join(f"{v:.3f}" for v in result.q))
        print(f"largest tracking error {result.max_tracking_error:.4f} deg")
        return 0 if result.success else 1
    finally:
        node.destroy_node()
        rclpy.try_shutdown()


if __name__ == "__main__":
    sys.exit(main())
