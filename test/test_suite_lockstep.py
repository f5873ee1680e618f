"""Lockstep in fast mode: the controller answers every state of a motion, the first one included.

The controller starts a motion at the first state after the state its request carries. A request made
while the simulation idles (``fast_idle_rtf`` > 0) may carry the very state the servo loop has just
published; the loop must not wait for a command of that state, which never comes (it would step past it
only after ``lockstep_timeout``, counted in /diagnostics as ``lockstep_timeouts``). A trajectory that
arrives after its motion's first state has that state answered then, once: a normal move leaves no
``stale_stamp`` drop. A motion that preempts another (a FollowJointTrajectory goal replacing one) answers
its first state even when the motion before it did: the driver may have booked the new motion's ACCEPTED
status (another topic) before it took the old command, which it then drops and waits for the new one.
"""

import time

import numpy as np
from action_msgs.msg import GoalStatus
from diagnostic_msgs.msg import DiagnosticArray
from trajectory_msgs.msg import JointTrajectory, JointTrajectoryPoint

from dexter_interfaces.srv import ReadArmQ
from dexter_model import RobotModel
from dexter_testing.client import diagnostic_values, wait_until
from dexter_testing.suite import Suite, move_arm_q
from fjt_client import TrajectoryClient, duration_msg, moveit_style_trajectory

MODEL = RobotModel.from_yaml("dexter")
HOME_DEG = MODEL.to_user(MODEL.home)


def test_moves_requested_while_idling_get_every_state_answered(ros, client):
    # A long timeout: had a state been left unanswered, the count below would show it.
    suite = Suite(driver_params={"fast_idle_rtf": 5.0, "lockstep_timeout": 10.0})
    try:
        suite.wait_ready(client)
        diagnostics = client.collect(DiagnosticArray, "/diagnostics")
        for k in range(6):
            target = HOME_DEG + np.array([8.0 if k % 2 == 0 else 0.0, 0, 0, 0, 0, 0, 0, 0])
            response = move_arm_q(client, target, velocity=1.0)
            assert response.success, response.message
            time.sleep(0.05 * k)  # requests at different points of the idle stepping
        seen = len(diagnostics)

        def report_after_the_moves():
            return next((v for v in map(diagnostic_values, diagnostics[seen:]) if v is not None), None)

        wait_until(lambda: report_after_the_moves() is not None, 30, what="a driver diagnostics report after the moves")
        assert report_after_the_moves()["lockstep_timeouts"] == "0", report_after_the_moves()
        # One command a state: none came second for a state already answered (the driver drops those as stale).
        assert "dropped joint_command stale_stamp" not in report_after_the_moves(), report_after_the_moves()
        assert report_after_the_moves()["servo_kernel"] == "c", "the driver runs the compiled servo kernel"
    finally:
        suite.stop()


def test_preempting_goals_get_their_first_state_answered(ros, client):
    # A long timeout: had a state been left unanswered, the count below would show it.
    suite = Suite(driver_params={"lockstep_timeout": 10.0})
    try:
        suite.wait_ready(client)
        diagnostics = client.collect(DiagnosticArray, "/diagnostics")
        fjt = TrajectoryClient(client)
        offset = np.radians([10.0, -5.0, 8.0, 4.0, 6.0, -5.0, -7.0, 4.0])
        home = JointTrajectory(joint_names=MODEL.joint_names, points=[JointTrajectoryPoint(
            positions=MODEL.home.tolist(), time_from_start=duration_msg(1.5))])
        for k in range(8):
            q0 = np.radians(client.call(ReadArmQ, "/dexter/read_arm_q").q)
            first = fjt.send(fjt.goal(moveit_style_trajectory(MODEL.joint_names, q0, q0 + offset, 2.0)))
            wait_until(lambda: len(first.feedback) > 5 + 3 * k, 60, what="the first goal under way")
            # One point, planned at once: its trajectory reaches the controller about when the state it
            # starts at does, in either order.
            second = fjt.send(fjt.goal(home)).wait()
            first.wait()
            assert first.status == GoalStatus.STATUS_ABORTED and "preempted" in first.result.error_string
            assert second.status == GoalStatus.STATUS_SUCCEEDED, second.result.error_string
        seen = len(diagnostics)
        wait_until(lambda: any(map(diagnostic_values, diagnostics[seen:])), 30, what="a driver diagnostics report")
        report = next(v for v in map(diagnostic_values, diagnostics[seen:]) if v is not None)
        assert report["lockstep_timeouts"] == "0", report
    finally:
        suite.stop()
