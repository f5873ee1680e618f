"""Faults: the controller lost in the middle of a full-speed move (killed, or frozen and resumed)."""

import pytest

from dexter_testing.faults import lose_controller


@pytest.mark.parametrize("how", ["kill", "freeze"])
def test_a_lost_controller_gives_a_controlled_stop_without_rebound_and_a_still_hold(ros, how):
    figures = lose_controller(how, mode="fast", hold_s=10.0)
    assert not figures.success and "controller stopped sending joint_command" in figures.answer, figures
    assert figures.ee_speed_mm_s > 100.0, figures  # it was cruising when the controller went
    assert figures.travel_mm <= figures.allowed_mm, figures
    assert figures.rebound_mm <= 0.1, figures
    assert figures.hold_window_s >= 9.9 and figures.hold_drift_mm <= 0.01, figures
    assert figures.watchdog_trips == 1, figures
    if how == "freeze":
        # The resumed controller's stale commands were dropped, not applied: the hold above covers
        # the time after SIGCONT too.
        assert figures.dropped_commands >= 1, figures
