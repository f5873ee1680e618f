"""The controller's pairing of motion requests and planned trajectories (no ROS).

A trajectory starts once its motion's request has been seen and found consistent with the arm,
whichever came first, at the first state after its request.
"""

import numpy as np

from dexter_common.drops import DropReason
from dexter_control.pairing import KEPT_MOTIONS, Dropped, MotionPairing, Received
from dexter_control.plausibility import StateHistory

MS = 1_000_000
AT_REST = [0.0, 0.5]


def pairing_with_states(*stamps_ms):
    """A pairing whose history holds a state at rest at each of ``stamps_ms``."""
    pairing = MotionPairing(StateHistory(span_ns=2000 * MS, tolerance=np.radians(0.05),
                                         max_velocity=np.full(2, 1.0), driver_gap_ns=1000 * MS))
    for stamp in stamps_ms:
        assert not pairing.state(stamp * MS, AT_REST).abandoned
    return pairing


def test_a_trajectory_after_its_request_starts_at_the_first_state_after_the_request():
    pairing = pairing_with_states(0, 4, 8)
    assert pairing.request(1, 4 * MS, AT_REST).started == []
    result = pairing.trajectory(1, 4 * MS, "trajectory 1")
    assert result.started == ["trajectory 1"] and result.dropped == []
    assert not pairing.tracks(4 * MS)  # the state the request carries
    assert pairing.tracks(4 * MS + 1) and pairing.tracks(8 * MS)


def test_a_trajectory_before_its_request_waits_for_it():
    pairing = pairing_with_states(0, 4)
    assert pairing.trajectory(1, 4 * MS, "trajectory 1").started == []
    assert pairing.request(1, 4 * MS, AT_REST).started == ["trajectory 1"]
    assert pairing.tracks(8 * MS) and not pairing.tracks(4 * MS)


def test_a_request_made_after_the_newest_state_is_checked_when_a_state_at_its_stamp_comes():
    pairing = pairing_with_states(0, 4)
    assert pairing.request(1, 8 * MS, AT_REST).started == []
    assert pairing.trajectory(1, 8 * MS, "trajectory 1").started == []  # its request is not checked yet
    assert pairing.state(6 * MS, AT_REST).started == []  # still older than the request
    result = pairing.state(8 * MS, AT_REST)
    assert result.started == ["trajectory 1"] and result.dropped == []
    assert not pairing.tracks(8 * MS) and pairing.tracks(12 * MS)


def test_an_unchecked_request_that_turns_out_inconsistent_is_dropped_when_checked():
    pairing = pairing_with_states(0, 4)
    pairing.request(1, 8 * MS, [0.3, 0.5])
    pairing.trajectory(1, 8 * MS, "trajectory 1")
    result = pairing.state(8 * MS, AT_REST)
    assert result.started == []
    assert [(d.received, d.reason, d.motion_id) for d in result.dropped] == [
        (Received.REQUEST, DropReason.START_MISMATCH, 1)]


def test_a_request_not_made_at_the_arm_is_dropped_and_its_trajectory_never_starts():
    pairing = pairing_with_states(0, 4)
    result = pairing.request(1, 4 * MS, [0.3, 0.5])
    assert result.started == [] and len(result.dropped) == 1
    dropped = result.dropped[0]
    assert (dropped.received, dropped.reason, dropped.motion_id) == (Received.REQUEST, DropReason.START_MISMATCH, 1)
    assert "J0 is" in dropped.detail and "from the measured joint state" in dropped.detail
    assert pairing.trajectory(1, 4 * MS, "trajectory 1").started == []


def test_the_trajectory_of_the_motion_started_last_is_the_same_motion_planned_again():
    pairing = pairing_with_states(0, 4)
    pairing.request(1, 4 * MS, AT_REST)
    assert pairing.trajectory(1, 4 * MS, "trajectory 1").started == ["trajectory 1"]
    again = pairing.trajectory(1, 4 * MS, "trajectory 1 re-sent")
    assert again.started == [] and again.dropped == []
    # The next motion starts as usual, and preempts it.
    pairing.request(2, 4 * MS, AT_REST)
    assert pairing.trajectory(2, 4 * MS, "trajectory 2").started == ["trajectory 2"]


def test_more_early_trajectories_than_kept_drop_the_oldest_as_unrequested():
    pairing = pairing_with_states(0)
    dropped = []
    for motion_id in range(1, KEPT_MOTIONS + 3):
        dropped += pairing.trajectory(motion_id, 0, f"trajectory {motion_id}").dropped
    assert dropped == [Dropped(Received.TRAJECTORY, DropReason.UNREQUESTED_MOTION, 1),
                       Dropped(Received.TRAJECTORY, DropReason.UNREQUESTED_MOTION, 2)]
    assert pairing.request(1, 0, AT_REST).started == []  # forgotten
    assert pairing.request(3, 0, AT_REST).started == ["trajectory 3"]  # kept


def test_more_unchecked_requests_than_kept_drop_the_oldest_as_future_stamps():
    pairing = pairing_with_states(0)
    dropped = []
    for motion_id in range(1, KEPT_MOTIONS + 2):
        dropped += pairing.request(motion_id, 4 * MS, AT_REST).dropped
        pairing.trajectory(motion_id, 4 * MS, f"trajectory {motion_id}")
    assert dropped == [Dropped(Received.REQUEST, DropReason.FUTURE_STAMP, 1)]
    result = pairing.state(4 * MS, AT_REST)
    # The requests kept are checked in the order they came; each later one preempts the one before.
    assert result.started == [f"trajectory {k}" for k in range(2, KEPT_MOTIONS + 2)]
    assert result.dropped == []


def test_a_new_driver_abandons_everything_kept():
    pairing = pairing_with_states(0, 4)
    pairing.request(1, 4 * MS, AT_REST)
    pairing.trajectory(1, 4 * MS, "trajectory 1")
    pairing.request(2, 4 * MS, AT_REST)  # requested, its trajectory still to come
    pairing.trajectory(3, 4 * MS, "trajectory 3")  # early
    pairing.request(4, 8 * MS, AT_REST)  # unchecked
    result = pairing.state(0, AT_REST)  # time went back: a restarted driver in fast mode
    assert result.abandoned and result.started == [] and result.dropped == []
    assert pairing.tracks(0)  # the new driver's states are tracked from its first on
    assert pairing.trajectory(2, 4 * MS, "trajectory 2").started == []  # its request is forgotten
    assert pairing.request(3, 0, AT_REST).started == []  # so is the early trajectory
    assert pairing.state(8 * MS, AT_REST).started == []  # and the unchecked request
    # A motion id the old driver used starts again when the new one requests it.
    pairing.request(1, 8 * MS, AT_REST)
    assert pairing.trajectory(1, 8 * MS, "new trajectory 1").started == ["new trajectory 1"]


def test_a_new_publisher_of_joint_states_abandons_even_with_stamps_going_on():
    pairing = pairing_with_states(0, 4)
    pairing.request(1, 4 * MS, AT_REST)
    result = pairing.state(8 * MS, AT_REST, new_driver=True)
    assert result.abandoned
    assert pairing.trajectory(1, 4 * MS, "trajectory 1").started == []
