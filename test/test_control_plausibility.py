"""The controller's checks of what it receives: requests start where the arm was; a new driver is noticed."""

import numpy as np

from dexter_control.plausibility import StateHistory

MS = 1_000_000


def history():
    return StateHistory(span_ns=2000 * MS, tolerance=np.radians(0.05), max_velocity=np.full(2, 1.0),
                        driver_gap_ns=1000 * MS)


def test_a_request_starting_at_a_recent_state_is_consistent():
    h = history()
    for k in range(10):
        h.add(4 * k * MS, [0.001 * k, 0.5])
    assert h.mismatch(20 * MS, [0.005, 0.5]) == ""
    assert h.mismatch(22 * MS, [0.005 + 0.0015, 0.5]) == ""  # between two states, within max speed


def test_a_made_up_request_is_refused_with_the_joint_named():
    h = history()
    h.add(0, [0.0, 0.5])
    assert "J1 is" in h.mismatch(0, [0.0, 0.6])
    assert "finite" in h.mismatch(0, [np.nan, 0.5])
    assert "finite" in h.mismatch(0, [0.0])
    assert "after the recent" in h.mismatch(5000 * MS, [0.0, 0.5])


def test_a_request_newer_than_every_state_waits_for_the_next_state():
    h = history()
    assert history().mismatch(0, [0.0, 0.5]) is None
    h.add(0, [0.0, 0.5])
    assert h.mismatch(3 * MS, [0.0, 0.5]) is None
    h.add(4 * MS, [0.0, 0.5])
    assert h.mismatch(3 * MS, [0.0, 0.5]) == ""


def test_time_going_back_or_a_long_gap_starts_a_new_driver():
    h = history()
    assert not h.add(10 * MS, [0.0, 0.0])
    assert not h.add(14 * MS, [0.0, 0.0])
    assert h.add(0, [0.0, 0.0])  # a restarted driver in fast mode
    assert not h.add(4 * MS, [0.0, 0.0])
    assert h.add(4 * MS + 1500 * MS, [0.0, 0.0])  # 1.5 s without a state
    assert h.mismatch(0, [0.0, 0.0]) == "stamped before the recent joint_states"


def test_a_state_from_a_publisher_that_was_not_there_before_is_a_new_driver():
    from dexter_control.plausibility import PublisherWatch

    watch = PublisherWatch()
    assert not watch.state(1)  # the first driver
    assert not watch.state(1)
    # Restarted before the old writer's lease ran out: two matched at the new driver's first state.
    assert watch.state(2)
    watch.lost(1)  # the old writer's lease ran out: not a new driver
    assert not watch.state(1)
    # Restarted after the lease ran out: the count fell to 0 in between, and is back to 1.
    watch.lost(0)
    assert watch.state(1)
    assert not watch.state(1)


def test_a_state_counted_before_its_writer_was_is_not_a_new_driver():
    from dexter_control.plausibility import PublisherWatch

    watch = PublisherWatch()
    assert not watch.state(0)  # the first state came before the matched count caught up
    assert not watch.state(1)  # the same driver
    # A restarted driver whose first state comes before its writer is counted is still a new one.
    watch.lost(0)
    assert watch.state(0)
    assert not watch.state(1)


def test_a_cleared_history_accepts_no_request_until_a_new_state_comes():
    h = history()
    h.add(0, [0.0, 0.5])
    h.clear()
    assert h.mismatch(0, [0.0, 0.5]) is None


def test_a_request_stamped_within_a_state_period_after_the_newest_state_is_checked_at_once():
    # The driver paused (or stepped) between two states stamps a request with its reading of a later control
    # step: no state may come until it plays again, so the request is checked against the newest state.
    h = StateHistory(span_ns=2000 * MS, tolerance=np.radians(0.05), max_velocity=np.full(2, 1.0),
                     driver_gap_ns=1000 * MS, lead_ns=4 * MS - 1)
    h.add(0, [0.0, 0.5])
    h.add(4 * MS, [0.0, 0.5])
    assert h.mismatch(7 * MS, [0.0, 0.5]) == ""
    assert h.mismatch(7 * MS, [0.002, 0.5]) == ""  # within the tolerance and what max speed allows in 3 ms
    assert "J0 is" in h.mismatch(7 * MS, [0.01, 0.5])
    assert h.mismatch(8 * MS, [0.0, 0.5]) is None  # a whole period on: the state at its stamp is awaited
