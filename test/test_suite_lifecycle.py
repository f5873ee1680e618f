"""Suite life cycle: determinism from a fresh start, missing and restarted nodes."""

import time

import numpy as np
from sensor_msgs.msg import JointState

from dexter_interfaces.msg import MotionStatus
from ros_harness import NodeProcess, stamp_s, wait_until
from suite import Suite
from test_suite_moves import HOME_DEG, move_q, read_q, wait_ready


def run_fresh_move():
    """A fresh suite (simulation paused while idle), one move, its joint states; then everything stops."""
    from ros_harness import RosClient

    suite = Suite(driver_params={"fast_idle_rtf": 0.0})
    client = RosClient("determinism_client")
    try:
        states = client.collect(JointState, "/dexter/joint_states")
        statuses = client.collect(MotionStatus, "/dexter/motion_status")
        wait_ready(client)
        response = move_q(client, HOME_DEG + [10.0, -5.0, 8.0, 0.0, 6.0, 0.0, -7.0, 4.0])
        assert response.success, response.message
        wait_until(lambda: any(s.state == MotionStatus.SUCCEEDED for s in statuses), 30, what="status")
        end = [stamp_s(s) for s in statuses if s.state == MotionStatus.SUCCEEDED][0]
        # Up to the state that completed the motion: afterwards the simulation pauses when it gets to it.
        return [(m.header.stamp.sec, m.header.stamp.nanosec, tuple(m.position)) for m in states if stamp_s(m) <= end]
    finally:
        client.close()
        suite.stop()


def run_fresh_goal():
    """The same with a FollowJointTrajectory goal (20 points, MoveIt style) instead of a service move."""
    from action_msgs.msg import GoalStatus

    from dexter_interfaces.srv import ReadArmQ
    from dexter_model import RobotModel
    from fjt_client import TrajectoryClient, moveit_style_trajectory
    from ros_harness import RosClient

    model = RobotModel.from_yaml("dexter")
    suite = Suite(driver_params={"fast_idle_rtf": 0.0})
    client = RosClient("determinism_goal_client")
    try:
        states = client.collect(JointState, "/dexter/joint_states")
        statuses = client.collect(MotionStatus, "/dexter/motion_status")
        wait_ready(client)
        action = TrajectoryClient(client)
        q0 = np.radians(client.call(ReadArmQ, "/dexter/read_arm_q").q)
        q1 = q0 + np.radians([10.0, -5.0, 8.0, 4.0, 6.0, -5.0, -7.0, 4.0])
        run = action.send(action.goal(moveit_style_trajectory(model.joint_names, q0, q1, 2.0))).wait()
        assert run.status == GoalStatus.STATUS_SUCCEEDED, run.result.error_string
        # (not the last feedback: a result can overtake the feedback still on its way, which is then dropped)
        wait_until(lambda: any(s.state == MotionStatus.SUCCEEDED for s in statuses), 30, what="status")
        end = [stamp_s(s) for s in statuses if s.state == MotionStatus.SUCCEEDED][0]
        return [(m.header.stamp.sec, m.header.stamp.nanosec, tuple(m.position)) for m in states if stamp_s(m) <= end]
    finally:
        client.close()
        suite.stop()


def test_the_same_trajectory_goal_from_a_fresh_start_gives_bit_identical_joint_states(ros):
    first = run_fresh_goal()
    second = run_fresh_goal()
    assert len(first) > 400
    assert first == second


def test_the_same_move_from_a_fresh_start_gives_bit_identical_joint_states(ros):
    first = run_fresh_move()
    second = run_fresh_move()
    assert len(first) > 100
    assert first == second


def test_missing_controller_is_named_and_nothing_moves(ros, client):
    suite = Suite(controller=False, driver_params={"fast_idle_rtf": 2.0})
    try:
        wait_ready(client, controller=False)
        before = read_q(client)
        deadline = time.monotonic() + 10.0
        while True:  # until the driver has discovered the planner (wall-clock discovery)
            response = move_q(client, HOME_DEG + [10.0, 0, 0, 0, 0, 0, 0, 0], discovery_timeout=0.0)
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
        wait_ready(client)
        statuses = client.collect(MotionStatus, "/dexter/motion_status")
        assert move_q(client, HOME_DEG + [50.0, 0, 0, 0, 0, 0, 0, 0], velocity=0.5, wait=False).success
        wait_until(lambda: any(s.state == MotionStatus.EXECUTING and s.progress > 0.1 for s in statuses), 60,
                   what="progress")
        states = client.collect(JointState, "/dexter/joint_states")
        suite.nodes["controller"].kill()
        killed_at = time.monotonic()
        # Lockstep waits lockstep_timeout (0.5 s) per state for the dead controller, then the
        # watchdog holds once command_timeout (20 ms) of sim time has passed the last reference.
        wait_until(lambda: states, 30, what="states")
        killed = stamp_s(states[-1])
        # The arm brakes to the position measured when the watchdog fired, then holds it.
        wait_until(lambda: stamp_s(states[-1]) > killed + 2.0, 60, what="2 s of sim time after the kill")
        late = np.array([m.position for m in states if stamp_s(m) > killed + 1.0])
        assert len(late) > 100, f"{len(late)} states in the last second"
        assert np.degrees(np.ptp(late, axis=0)).max() < 0.01, np.degrees(np.ptp(late, axis=0))
        assert time.monotonic() > killed_at
        def controller_endpoints():
            return {bytes(info.endpoint_gid) for info in
                    client.node.get_subscriptions_info_by_topic("/dexter/planned_trajectory")}

        stale = controller_endpoints()
        suite.nodes["controller"] = NodeProcess("dexter_controller")
        wait_until(lambda: controller_endpoints() - stale, 30, what="the restarted controller to be discovered")
        # A new DDS participant can take a few seconds of wall time to match every endpoint of the
        # running nodes (discovery), longer than the 2 s answer budget of one request: ask again.
        for _ in range(10):
            response = move_q(client, HOME_DEG)
            if "no answer" not in response.message:
                break
        assert response.success, response.message
    finally:
        suite.stop()
