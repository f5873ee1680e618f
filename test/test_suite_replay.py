"""Deterministic replay: the same sequence of waited-for moves from a fresh start gives bit-identical joint_states.

With ``fast_idle_rtf:=0`` the simulation pauses while idle, and the end of a motion (the controller's
final hold, then the pause) happens at a step fixed by sim time alone; so does the start of the next one
(the request carries the state the simulation paused at, and the controller starts at the first state
after it, whichever of the two it received first). A ``stop`` sent mid-move arrives at a
wall-clock-dependent sim time and is outside this promise.
"""

import numpy as np
import pytest
from sensor_msgs.msg import JointState

from dexter_interfaces.srv import MoveArmC, MoveArmC7, MoveArmQ, ReadArmQ
from dexter_model import RobotModel
from dexter_testing.client import RosClient
from dexter_testing.suite import Suite, move_arm_q

MODEL = RobotModel.from_yaml("dexter")
HOME = MODEL.home
Q_MOVE = MODEL.to_user(HOME + np.radians([10.0, -5.0, 8.0, 0.0, 6.0, 0.0, -7.0, 4.0]))
C_GOAL = HOME + np.radians([0.0, 5.0, -5.0, 5.0, -5.0, 5.0, -5.0, 0.0])
C7_GOAL = HOME + np.radians([8.0, 0.0, 5.0, 0.0, -5.0, 0.0, 5.0, 0.0])


def cartesian(q):
    return MODEL.pose(q).tolist(), float(np.degrees(MODEL.elbow_angle(q)))


def four_moves(client):
    """The four waited-for moves (q, c, c7, q), each asserted to succeed; returns the final read_arm_q
    ``(message, q)`` (the message names the sim time of the reading)."""
    answers = [move_arm_q(client, Q_MOVE)]
    p, elbow = cartesian(C_GOAL)
    answers.append(client.call(MoveArmC, "/dexter/move_arm_c",
                               MoveArmC.Request(p=p, elbow=elbow, velocity=1.0, wait=True), timeout=300.0))
    p, elbow = cartesian(C7_GOAL)
    answers.append(client.call(MoveArmC7, "/dexter/move_arm_c7", MoveArmC7.Request(
        p=p, elbow=elbow, j0=float(np.degrees(C7_GOAL[0])), velocity=0.7, wait=True), timeout=300.0))
    answers.append(client.call(MoveArmQ, "/dexter/move_arm_q",
                               MoveArmQ.Request(q=MODEL.to_user(HOME).tolist(), velocity=0.6, wait=True),
                               timeout=300.0))
    assert all(a.success for a in answers), [a.message for a in answers]
    final = client.call(ReadArmQ, "/dexter/read_arm_q")
    return final.message, tuple(final.q)


def run_sequence(transmission="cable"):
    """A fresh suite, four waited-for moves (q, c, c7, q); every joint state received, keyed by stamp."""
    # A long lockstep budget: on a loaded machine a state's command may come later than the default 0.5 s
    # of wall time, and the driver would step on without it; the promise is for commands that come.
    suite = Suite(driver_params={"fast_idle_rtf": 0.0, "lockstep_timeout": 10.0, "transmission": transmission})
    client = RosClient("replay_client")
    try:
        states = client.collect(JointState, "/dexter/joint_states", depth=100000)
        suite.wait_ready(client)
        final = four_moves(client)
        observed = {(m.header.stamp.sec, m.header.stamp.nanosec): tuple(m.position) for m in states}
        return observed, final
    finally:
        client.close()
        suite.stop()


@pytest.mark.parametrize("transmission", ["rigid", "cable"])
def test_four_moves_from_a_fresh_start_give_bit_identical_joint_states(ros, transmission):
    (first, final_first), (second, final_second) = run_sequence(transmission), run_sequence(transmission)
    # The same final encoder reading at the same sim time ("encoder reading at t = ..."): both runs
    # paused at the same step, at the same place.
    assert final_first == final_second
    common = first.keys() & second.keys()
    # Every state both observers received is identical; an observer sharing two cores with the suite
    # may miss some (the driver's joint_states writer keeps its last 10).
    assert len(common) >= 0.9 * max(len(first), len(second)) and len(common) > 1000
    assert all(first[k] == second[k] for k in common), "joint states differ"
