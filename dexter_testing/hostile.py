"""A foreign node flooding the suite's topics with what the genuine nodes must drop (tests of hostile traffic).

Run as its own process (``python -m dexter_testing.hostile SECONDS [MOTION [RATE]]``: from when
motion MOTION or a later one is executing, RATE rounds of 17 messages per second) so that its flood does not starve
the observer of the test: it subscribes to ``joint_states`` and ``motion_status`` (what anyone on the
domain can see), builds each round from them, and publishes as fast as it can for SECONDS wall seconds,
then prints how many messages it sent.
"""

import math
import sys
import time

import numpy as np

from dexter_model import RobotModel

MODEL = RobotModel.from_yaml("dexter")
N = MODEL.n


def stamp_ns(msg):
    stamp = msg.header.stamp if hasattr(msg, "header") else msg.stamp
    return int(stamp.sec) * 1_000_000_000 + int(stamp.nanosec)


def stamp(ns):
    from builtin_interfaces.msg import Time

    return Time(sec=int(ns // 1_000_000_000), nanosec=int(ns % 1_000_000_000))


def hostile_messages(states, statuses, k):
    """The k-th round of foreign messages, built from what anyone on the domain can see."""
    from trajectory_msgs.msg import JointTrajectoryPoint

    from dexter_interfaces.msg import JointCommand, MotionRequest, MotionStatus, PlannedTrajectory

    latest = stamp_ns(states[-1]) if states else 0
    # The running motion: the newest one executing (the foreign ids of this module are 10,000 and up).
    running = max((m.motion_id for m in statuses if m.motion_id < 10_000 and m.state == MotionStatus.EXECUTING),
                  default=1)
    q = np.array(states[-1].position) if states else MODEL.home
    far = np.clip(q + np.radians(40.0), MODEL.limits.lower, MODEL.limits.upper)
    ten = [0.004 * i for i in range(10)]
    commands = [
        JointCommand(stamp=stamp(latest), motion_id=running, sample_times=ten, position=[math.nan] * 80,
                     velocity=[0.0] * 80, effort=[0.0] * 80),
        JointCommand(stamp=stamp(latest), motion_id=running, sample_times=ten, position=[0.0] * 7,
                     velocity=[0.0] * 7, effort=[0.0] * 7),
        JointCommand(stamp=stamp(latest), motion_id=running, sample_times=[0.0], position=far.tolist(),
                     velocity=[0.0] * N, effort=[0.0] * N),
        JointCommand(stamp=stamp(latest + 10_000_000_000), motion_id=running, sample_times=[0.0],
                     position=q.tolist(), velocity=[0.0] * N, effort=[0.0] * N),
        JointCommand(stamp=stamp(max(0, latest - 2_000_000_000)), motion_id=running, sample_times=[0.0],
                     position=q.tolist(), velocity=[0.0] * N, effort=[0.0] * N),
        JointCommand(stamp=stamp(latest), motion_id=max(0, running - 1), mode=JointCommand.MODE_HOLD),
        JointCommand(stamp=stamp(latest), motion_id=10_000 + k, sample_times=[0.0], position=q.tolist(),
                     velocity=[0.0] * N, effort=[0.0] * N),
        JointCommand(stamp=stamp(latest), motion_id=0, sample_times=[0.0], position=far.tolist(),
                     velocity=[0.0] * N, effort=[0.0] * N),
    ]
    request = MotionRequest(stamp=stamp(latest), motion_id=20_000 + k, type=MotionRequest.TYPE_JOINT,
                            start_position=(q + 0.3).tolist(), goal_position=far.tolist(), velocity=1.0)
    bad_request = MotionRequest(stamp=stamp(latest), motion_id=30_000 + k, type=MotionRequest.TYPE_JOINT,
                                start_position=[math.nan] * N, goal_position=[0.0] * 3, velocity=7.0)
    stop_unknown = MotionRequest(stamp=stamp(latest), motion_id=40_000 + k, type=MotionRequest.TYPE_STOP)
    trajectory = PlannedTrajectory(stamp=stamp(latest), motion_id=50_000 + k, type=MotionRequest.TYPE_JOINT,
                                   success=True, duration=1.0)
    trajectory.trajectory.joint_names = list(MODEL.joint_names)
    trajectory.trajectory.points = [JointTrajectoryPoint(positions=far.tolist(), velocities=[0.0] * N,
                                                         accelerations=[0.0] * N)]
    statuses_out = [
        MotionStatus(stamp=stamp(latest), motion_id=max(0, running - 1), state=MotionStatus.SUCCEEDED),
        MotionStatus(stamp=stamp(latest), motion_id=60_000 + k, state=MotionStatus.ABORTED),
        MotionStatus(stamp=stamp(latest), motion_id=running, state=200),
        MotionStatus(stamp=stamp(latest + 10_000_000_000), motion_id=running, state=MotionStatus.SUCCEEDED),
        # Sim time 0: before the request of any motion but the first (the test makes a move first).
        MotionStatus(stamp=stamp(0), motion_id=running, state=MotionStatus.ABORTED),
    ]
    return commands, [request, bad_request, stop_unknown], [trajectory], statuses_out



def main(argv=None):
    """Flood for ``argv[1]`` wall seconds; prints the number of messages sent."""
    from dexter_common.ros_env import ensure_localhost_discovery

    ensure_localhost_discovery()  # the domain is the test's (inherited environment)
    import rclpy
    from rclpy.executors import SingleThreadedExecutor
    from rclpy.qos import QoSProfile, ReliabilityPolicy
    from sensor_msgs.msg import JointState

    from dexter_interfaces.msg import JointCommand, MotionRequest, MotionStatus, PlannedTrajectory

    argv = argv or sys.argv
    seconds = float(argv[1])
    # Optionally hold the flood until motion ``first_motion`` (or a later one) is executing.
    first_motion = int(argv[2]) if len(argv) > 2 else 0
    # Rounds per wall second (0: as fast as possible); one round is 17 messages.
    rate = float(argv[3]) if len(argv) > 3 else 0.0
    rclpy.init()
    node = rclpy.create_node("foreign_node", start_parameter_services=False)
    states, statuses = [], []
    node.create_subscription(JointState, "/dexter/joint_states", states.append, 10)
    node.create_subscription(MotionStatus, "/dexter/motion_status", statuses.append, 100)
    qos = QoSProfile(depth=10, reliability=ReliabilityPolicy.RELIABLE)
    publishers = {t: node.create_publisher(m, f"/dexter/{t}", qos) for t, m in (
        ("joint_command", JointCommand), ("motion_request", MotionRequest),
        ("planned_trajectory", PlannedTrajectory), ("motion_status", MotionStatus))}
    executor = SingleThreadedExecutor()
    executor.add_node(node)
    from dexter_interfaces.msg import MotionStatus as Status

    while first_motion and not any(m.motion_id >= first_motion and m.state == Status.EXECUTING for m in statuses):
        executor.spin_once(timeout_sec=0.01)
    print("flooding", flush=True)
    start = time.monotonic()
    sent, k, end = 0, 0, start + seconds
    try:  # noqa: SIM105 - Ctrl-C (the test's stop) ends the flood and still reports
        while time.monotonic() < end:
            executor.spin_once(timeout_sec=0.0)
            del states[:-1], statuses[:-50]
            commands, requests, trajectories, fake_statuses = hostile_messages(states, statuses, k)
            for topic, messages in (("joint_command", commands), ("motion_request", requests),
                                    ("planned_trajectory", trajectories), ("motion_status", fake_statuses)):
                for msg in messages:
                    publishers[topic].publish(msg)
                sent += len(messages)
            k += 1
            if rate > 0.0:
                time.sleep(max(0.0, start + k / rate - time.monotonic()))
    except KeyboardInterrupt:
        pass
    finally:
        print(f"sent {sent}", flush=True)
        node.destroy_node()
        rclpy.try_shutdown()
    return 0


if __name__ == "__main__":
    sys.exit(main())
