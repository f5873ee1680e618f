"""Lockstep in fast mode: the controller answers every state of a motion, the first one included.

The controller starts a motion at the first state after the state its request carries. A request made
while the simulation idles (``fast_idle_rtf`` > 0) may carry the very state the servo loop has just
published; the loop must not wait for a command of that state, which never comes (it would step past it
only after ``lockstep_timeout``, counted in /diagnostics as ``lockstep_timeouts``).
"""

import time

import numpy as np
from diagnostic_msgs.msg import DiagnosticArray

from dexter_model import RobotModel
from dexter_testing.client import diagnostic_values, wait_until
from dexter_testing.suite import Suite, move_arm_q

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
        assert report_after_the_moves()["servo_kernel"] == "c", "the driver runs the compiled servo kernel"
    finally:
        suite.stop()
