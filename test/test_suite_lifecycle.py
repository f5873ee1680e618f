"""Suite life cycle: missing and restarted nodes (determinism from a fresh start: test_suite_replay)."""

import time

import numpy as np
from diagnostic_msgs.msg import DiagnosticArray
from sensor_msgs.msg import JointState

from dexter_interfaces.msg import MotionStatus
from dexter_interfaces.srv import ReadArmQ
from dexter_model import RobotModel
from dexter_testing.client import diagnostic_values, stamp_s, wait_until
from dexter_testing.processes import NodeProcess
from dexter_testing.suite import Suite, held, move_arm_q

MODEL = RobotModel.from_yaml("dexter")
HOME_DEG = MODEL.to_user(MODEL.home)


def read_q(client):
    return np.array(client.call(ReadArmQ, "/dexter/read_arm_q").q)


def run_fresh_goal():
    """The same with a FollowJointTrajectory goal (20 points, MoveIt style) instead of a service move."""
    from action_msgs.msg import GoalStatus

    from dexter_interfaces.srv import ReadArmQ
    from dexter_model import RobotModel
    from fjt_client import TrajectoryClient, moveit_style_trajectory
    from dexter_testing.client import RosClient

    model = RobotModel.from_yaml("dexter")
    suite = Suite(driver_params={"fast_idle_rtf": 0.0, "lockstep_timeout": 10.0})
    client = RosClient("determinism_goal_client")
    try:
        states = client.collect(JointState, "/dexter/joint_states")
        statuses = client.collect(MotionStatus, "/dexter/motion_status")
        suite.wait_ready(client)
        action = TrajectoryClient(client)
        q0 = np.radians(client.call(ReadArmQ, "/dexter/read_arm_q").q)
        q1 = q0 + np.radians([10.0, -5.0, 8.0, 4.0, 6.0, -5.0, -7.0, 4.0])
        run = action.send(action.goal(moveit_style_trajectory(model.joint_names, q0, q1, 2.0))).wait()
        assert run.status == GoalStatus.STATUS_SUCCEEDED, run.result.error_string
        # (not the last feedback: a result can overtake the feedback still on its way, which is then dropped)
        wait_until(lambda: any(s.state == MotionStatus.SUCCEEDED for s in statuses), 30, what="status")
        end = [stamp_s(s) for s in statuses if s.state == MotionStatus.SUCCEEDED][0]
        wait_until(lambda: states and stamp_s(states[-1]) >= end, 30, what="the states up to the status")
        observed = {(m.header.stamp.sec, m.header.stamp.nanosec): tuple(m.position) for m in states
                    if stamp_s(m) <= end}
        return observed, end
    finally:
        client.close()
        suite.stop()


def test_the_same_trajectory_goal_from_a_fresh_start_gives_bit_identical_joint_states(ros):
    (first, first_end), (second, second_end) = run_fresh_goal(), run_fresh_goal()
    assert first_end == second_end  # completed at the same state
    common = first.keys() & second.keys()
    # An observer sharing two cores with the suite may miss a few states; every one both saw is identical.
    assert len(common) > 400 and len(common) >= 0.9 * max(len(first), len(second))
    assert all(first[k] == second[k] for k in common)


def test_missing_controller_is_named_and_nothing_moves(ros, client):
    suite = Suite(controller=False, driver_params={"fast_idle_rtf": 2.0})
    try:
        suite.wait_ready(client)
        before = read_q(client)
        deadline = time.monotonic() + 10.0
        while True:  # until the driver has discovered the planner (wall-clock discovery)
            response = move_arm_q(client, HOME_DEG + [10.0, 0, 0, 0, 0, 0, 0, 0], discovery_timeout=0.0)
            if "planner not running" not in response.message or time.monotonic() > deadline:
                break
            time.sleep(0.2)
        assert not response.success and "controller not running" in response.message, response.message
        np.testing.assert_allclose(read_q(client), before, atol=0.005)
    finally:
        suite.stop()


def test_a_killed_controller_makes_the_arm_hold_and_a_restarted_one_resumes(ros, client):
    suite = Suite(driver_params={"fast_idle_rtf": 2.0})
    try:
        suite.wait_ready(client)
        statuses = client.collect(MotionStatus, "/dexter/motion_status", matched=True)
        diagnostics = client.collect(DiagnosticArray, "/diagnostics")
        goal_j0 = HOME_DEG[0] + 50.0
        assert move_arm_q(client, HOME_DEG + [50.0, 0, 0, 0, 0, 0, 0, 0], velocity=0.5, wait=False).success
        wait_until(lambda: any(s.state == MotionStatus.EXECUTING and s.progress > 0.1 for s in statuses), 60,
                   what="progress")
        states = client.collect(JointState, "/dexter/joint_states")
        suite.nodes["controller"].kill()
        # Lockstep waits lockstep_timeout (0.5 s) per state for the dead controller, then the
        # watchdog holds once command_timeout (20 ms) of sim time has passed the last reference.
        wait_until(lambda: states, 30, what="states")
        killed = stamp_s(states[-1])
        # The arm brakes to a stop along its path, then holds.
        late = held(states, after_s=killed + 1.0)
        assert len(late) > 100, f"{len(late)} states in the last 1.5 s"
        assert np.degrees(np.ptp(late, axis=0)).max() < 0.01, np.degrees(np.ptp(late, axis=0))
        # The hold is the watchdog's (not the end of the motion): it tripped, and J0 stopped short of its goal.
        wait_until(lambda: any(int((diagnostic_values(d) or {}).get("watchdog_trips", 0)) >= 1 for d in diagnostics),
                   30, what="a watchdog trip in /diagnostics")
        assert np.degrees(late[-1][0]) < goal_j0 - 5.0, np.degrees(late[-1][0])
        assert not any(s.state == MotionStatus.SUCCEEDED for s in statuses)

        def controller_endpoints():
            return {bytes(info.endpoint_gid) for info in
                    client.node.get_subscriptions_info_by_topic("/dexter/planned_trajectory")}

        stale = controller_endpoints()
        suite.nodes["controller"] = NodeProcess("dexter_controller")
        wait_until(lambda: controller_endpoints() - stale, 30, what="the restarted controller to be discovered")
        # A new DDS participant can take a few seconds of wall time to match every endpoint of the
        # running nodes (discovery): the driver may not list it yet ("controller not running", although
        # this client already sees it), or the request may miss the 2 s answer budget. Ask again.
        responses = []

        def move_home_answered():
            responses.append(move_arm_q(client, HOME_DEG))
            return not any(s in responses[-1].message for s in ("no answer", "controller not running"))

        wait_until(move_home_answered, 60, interval=0.2, what="the driver to reach the restarted controller")
        assert responses[-1].success, responses[-1].message
    finally:
        suite.stop()
