"""Faults: the controller lost in the middle of a full-speed move (killed, or frozen and resumed).

The stop's targets (travel, no rebound beyond 0.1 mm, a still hold) are checked here on the default cable
arm for a kill and on the rigid arm for a freeze; ``bench/bench_faults.py`` prints all four cases, and
``test_driver_stop`` checks the stop ramp on the servo core. The travel is measured from the driver's
newest applied command (its stamp is in ``/diagnostics``), not from the newest one the test saw: a
controller killed while it sends may reach the driver with one command more than this observer.
"""

import pytest

from dexter_testing.faults import lose_controller


@pytest.mark.parametrize("how, transmission", [("kill", "cable"), ("freeze", "rigid")])
def test_a_lost_controller_gives_a_controlled_stop_without_rebound_and_a_still_hold(ros, how, transmission):
    figures = lose_controller(how, mode="fast", hold_s=10.0, transmission=transmission)
    assert not figures.success and "controller stopped sending joint_command" in figures.answer, figures
    assert figures.ee_speed_mm_s > 100.0, figures  # it was cruising when the controller went
    assert figures.travel_mm <= figures.allowed_mm, figures
    assert figures.rebound_mm <= 0.1, figures
    assert figures.hold_window_s >= 9.9 and figures.hold_drift_mm <= 0.01, figures
    assert figures.watchdog_trips == 1, figures
    if how == "freeze":
        # The resumed controller either saw the gap in joint_states and abandoned the motion, or sent
        # what it had queued at SIGSTOP: each such stale command was dropped, not applied (the hold
        # above covers the time after SIGCONT too).
        assert figures.dropped_commands >= figures.stale_commands, figures


def test_a_driver_killed_mid_move_and_restarted_gets_no_stale_command_and_moves_again(ros, client):
    from diagnostic_msgs.msg import DiagnosticArray

    from dexter_interfaces.msg import MotionStatus
    from dexter_model import RobotModel
    from dexter_testing.client import newest_diagnostic_values, wait_until
    from dexter_testing.processes import NodeProcess
    from dexter_testing.suite import Suite, move_arm_q

    model = RobotModel.from_yaml("dexter")
    home = model.to_user(model.home)
    suite = Suite(driver_params={"fast_idle_rtf": 2.0})
    try:
        suite.wait_ready(client)
        statuses = client.collect(MotionStatus, "/dexter/motion_status", matched=True)
        assert move_arm_q(client, home + [60.0, 0, 0, 0, 0, 0, 0, 0], velocity=0.5, wait=False).success
        wait_until(lambda: any(s.state == MotionStatus.EXECUTING and s.progress > 0.2 for s in statuses), 60,
                   what="the move executing")
        suite.nodes["driver"].kill()
        diagnostics = client.collect(DiagnosticArray, "/diagnostics")
        suite.nodes["driver"] = NodeProcess("dexter_driver", {"mode": "fast", "fast_idle_rtf": 2.0})
        suite.wait_ready(client)

        def driver_values():
            return newest_diagnostic_values(diagnostics)

        wait_until(lambda: driver_values() is not None, 30, what="the new driver's diagnostics")
        # The controller abandoned the old driver's motion: nothing of it reached the new driver (which
        # would have dropped and counted it: not a motion of its own).
        values = driver_values()
        assert int(values.get("dropped_total", 0)) == 0, {k: v for k, v in values.items() if "drop" in k or "/" in k}
        response = move_arm_q(client, home, velocity=1.0)
        assert response.success, response.message
    finally:
        suite.stop()
