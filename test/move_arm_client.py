"""MoveArm goals (``/dexter/move_arm``) from a test client's node, whose executor spins in the background."""

from dexter_interfaces.action import MoveArm
from dexter_testing.client import wait_until

Goal = MoveArm.Goal


def goal_q(q, velocity=1.0):
    """A MODE_Q goal to the joint angles ``q`` (deg)."""
    return Goal(mode=Goal.MODE_Q, target=[float(v) for v in q], velocity=velocity)


class ActionCaller:
    """One MoveArm action client on a :class:`~dexter_testing.client.RosClient`'s node.

    Several callers on the same node are several clients of the server (each its own goal ids).
    """

    def __init__(self, client, name="/dexter/move_arm"):
        from rclpy.action import ActionClient

        from dexter_common import topics

        self.client = client
        self.action = ActionClient(client.node, MoveArm, name, feedback_sub_qos_profile=topics.STATUS)
        assert self.action.wait_for_server(timeout_sec=30), f"no action server {name}"

    def send(self, goal, timeout=30.0, retry=False):
        """Send a goal; returns (goal handle, feedback list).

        ``retry``: send it again if no goal response comes within 10 s: a just-started server and a
        fresh client may still be matching endpoints (DDS drops what crosses that). Only for goals that
        may safely be sent twice.
        """
        feedback = []

        def send():
            return self.action.send_goal_async(goal, feedback_callback=lambda m: feedback.append(m.feedback))

        future = self.client.in_spin_thread(send)
        if retry:
            try:
                wait_until(future.done, 10.0, what="goal response")
            except TimeoutError:
                future = self.client.in_spin_thread(send)
        wait_until(future.done, timeout, what="goal response")
        handle = future.result()
        assert handle.accepted
        return handle, feedback

    def result(self, handle, timeout=120.0):
        """(GoalStatus status, MoveArm.Result) of a goal."""
        future = self.client.in_spin_thread(handle.get_result_async)
        wait_until(future.done, timeout, what="goal result")
        return future.result().status, future.result().result

    def cancel(self, handle, timeout=30.0):
        """Ask to cancel a goal; returns the cancel response."""
        future = self.client.in_spin_thread(handle.cancel_goal_async)
        wait_until(future.done, timeout, what="cancel response")
        return future.result()

    def run(self, goal, timeout=120.0, retry=False):
        """Send a goal and wait for its end: (status, result, feedback list)."""
        handle, feedback = self.send(goal, retry=retry)
        status, result = self.result(handle, timeout)
        return status, result, feedback
