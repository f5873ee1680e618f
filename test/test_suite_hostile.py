"""Hostile topic traffic: foreign messages on the suite's topics while a motion runs change nothing.

A foreign node (``dexter_testing.hostile``, its own process) publishes, while a move runs, joint commands (NaN, wrong lengths, stamps in the past and
the future, the running motion's id with huge jumps, old and unknown motion ids, motion id 0 with direct
commands off) at full rate, motion requests and planned trajectories of unknown motions (some
malformed), and motion statuses of old and unknown motions, of unknown states, and of the running
motion stamped in the future or before its request. The simulation is deterministic in fast mode
with the idle pause: the joint states of the same move with and without the traffic must be identical,
and every drop is counted in /diagnostics.
"""

import re
import sys
import time

import numpy as np
from diagnostic_msgs.msg import DiagnosticArray
from sensor_msgs.msg import JointState

from dexter_interfaces.srv import ReadArmQ
from dexter_model import RobotModel
from dexter_testing.client import RosClient, drop_counts, newest_diagnostic_values, wait_until
from dexter_testing.processes import ChildProcess
from dexter_testing.suite import Suite, move_arm_q

MODEL = RobotModel.from_yaml("dexter")
#: Rounds of 17 foreign messages per wall second: about 340 messages/s. A flood of 10,000 messages/s
#: saturates the rclpy executors of this 2-core machine: nothing foreign is applied, but the lockstep
#: then times out and the arm brakes to a controlled stop (see README, "Hostile traffic").
FLOOD_ROUNDS_S = 20
GOAL_DEG = MODEL.to_user(MODEL.home + np.radians([15.0, -8.0, 10.0, 5.0, 8.0, -5.0, -9.0, 6.0]))


def run_move(hostile):
    """A fresh suite (idle pause), two moves; with ``hostile`` a foreign process floods the topics during
    the second. Returns the joint states by stamp, the driver's and the controller's diagnostics, the
    number of foreign messages."""
    # A long lockstep budget: on a loaded machine the controller, sharing two cores with the flood, may
    # answer a state late; the comparison is in sim time, and must not depend on how late.
    suite = Suite(driver_params={"fast_idle_rtf": 0.0, "lockstep_timeout": 10.0})
    client = RosClient("hostile_observer")
    flood = None
    try:
        states = client.collect(JointState, "/dexter/joint_states", depth=100000)
        diagnostics = client.collect(DiagnosticArray, "/diagnostics")
        suite.wait_ready(client)
        # A first move, so that the measured one starts after sim time 0 (a status stamped before its
        # request can then be told apart), the same in both runs.
        assert move_arm_q(client, MODEL.to_user(MODEL.home + np.radians([3.0, 0, 0, 0, 0, 0, 0, 0]))).success
        def latest(prefix):
            return newest_diagnostic_values(diagnostics, prefix)

        if hostile:
            # The flood starts once the measured motion (the second) executes: a running motion is what
            # foreign traffic must not change. (A flood of requests before it would delay its planning.)
            flood = ChildProcess([sys.executable, "-m", "dexter_testing.hostile", "300", "2", str(FLOOD_ROUNDS_S)],
                                 "foreign_node")
            wait_until(lambda: client.node.count_publishers("/dexter/motion_status") >= 3, 60,
                       what="the foreign node")
            time.sleep(2.0)  # its subscriptions matched too
        response = move_arm_q(client, GOAL_DEG, velocity=0.6, timeout=600.0)
        sent = 0
        if flood is not None:
            flood.stop()
            sent = int(re.search(r"sent (\d+)", flood.output()).group(1))
        assert response.success, (response.message, suite.nodes["driver"].output()[-3000:])
        wait_until(lambda: latest("/dexter/dexter_driver:") and latest("/dexter/dexter_controller:"), 30,
                   what="diagnostics")
        time.sleep(1.5)  # the counts of the end of the flood
        final = client.call(ReadArmQ, "/dexter/read_arm_q")
        observed = {(m.header.stamp.sec, m.header.stamp.nanosec): tuple(m.position) for m in states}
        values = latest("/dexter/dexter_driver:")
        values["log"] = "" if values.get("lockstep_timeouts") == "0" else "\n".join(
            f"--- {name}:\n{suite.nodes[name].output()[-3000:]}" for name in ("driver", "controller", "planner"))
        return (observed, (final.message, tuple(final.q)), values, latest("/dexter/dexter_controller:"), sent)
    finally:
        if flood is not None:
            flood.stop()
        client.close()
        suite.stop()


def test_foreign_traffic_changes_nothing_and_every_drop_is_counted(ros):
    clean, clean_final, clean_driver, _, _ = run_move(hostile=False)
    flooded, flooded_final, driver, controller, sent = run_move(hostile=True)
    assert sent > 200, sent
    common = clean.keys() & flooded.keys()
    differ = sorted(k for k in common if clean[k] != flooded[k])
    why = {"first differing state (s, ns)": differ[:1], "differing states": len(differ), "common": len(common),
           "lockstep_timeouts (clean, flooded)": (clean_driver.get("lockstep_timeouts"),
                                                  driver.get("lockstep_timeouts")),
           "drops": drop_counts(driver), "driver log": driver["log"]}
    # The same final encoder reading at the same sim time ("encoder reading at t = ..."): the motion
    # ended at the same step, at the same place.
    assert clean_final == flooded_final, why
    # The observer shares two cores with the flood and may miss states (the driver's joint_states
    # writer keeps the last 10); every state it did receive must be the same, to the bit.
    assert len(common) >= 0.5 * len(clean)
    assert all(clean[k] == flooded[k] for k in common), "the foreign traffic changed the motion"
    dropped = drop_counts(driver)
    # Each foreign command is dropped for the first check it fails (test_driver_gate has one per reason).
    for reason in ("not_the_running_motion", "old_motion", "stale_stamp", "future_stamp"):
        assert dropped.get(f"dropped joint_command {reason}", 0) > 0, (reason, dropped)
    for reason in ("not_the_running_motion", "old_motion", "unknown_state", "future_stamp", "stale_stamp"):
        assert dropped.get(f"dropped motion_status {reason}", 0) > 0, (reason, dropped)
    assert int(controller.get("dropped motion_request start_mismatch", 0)) > 0, controller
