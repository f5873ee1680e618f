"""FollowJointTrajectory goals the way MoveIt sends them, and an rclpy ActionClient that waits on futures.

MoveIt's time parameterisation gives dense points with positions, velocities
and accelerations, the first at time 0 at the present state and the last at
rest; :func:`moveit_style_trajectory` builds such a trajectory from a quintic
time law sampled at ``points`` instants.
"""

import threading
import time
from dataclasses import dataclass, field

import numpy as np

ACTION = "/dexter/arm_controller/follow_joint_trajectory"
#: GoalStatus values of a goal that has ended (SUCCEEDED, CANCELED, ABORTED).
TERMINAL = (4, 5, 6)


def duration_msg(seconds):
    from builtin_interfaces.msg import Duration

    sec, nanosec = divmod(int(round(seconds * 1e9)), 1_000_000_000)
    return Duration(sec=sec, nanosec=nanosec)


def moveit_style_trajectory(joint_names, q_start, q_goal, duration, points=20):
    """A JointTrajectory from ``q_start`` to ``q_goal`` (rad) in ``duration`` s: ``points`` points of a quintic
    law, each with positions, velocities and accelerations (the first at time 0, the last at rest)."""
    from trajectory_msgs.msg import JointTrajectory, JointTrajectoryPoint

    q_start, q_goal = np.asarray(q_start, dtype=float), np.asarray(q_goal, dtype=float)
    delta = q_goal - q_start
    trajectory = JointTrajectory(joint_names=list(joint_names))
    for t in np.linspace(0.0, duration, points):
        s = t / duration
        r = 10 * s**3 - 15 * s**4 + 6 * s**5
        dr = (30 * s**2 - 60 * s**3 + 30 * s**4) / duration
        ddr = (60 * s - 180 * s**2 + 120 * s**3) / duration**2
        trajectory.points.append(JointTrajectoryPoint(
            positions=(q_start + r * delta).tolist(), velocities=(dr * delta).tolist(),
            accelerations=(ddr * delta).tolist(), time_from_start=duration_msg(t)))
    trajectory.points[-1].velocities = [0.0] * len(joint_names)
    trajectory.points[-1].accelerations = [0.0] * len(joint_names)
    return trajectory


def joint_tolerances(names, position=0.0, velocity=0.0):
    """One control_msgs/JointTolerance per name, the same values for each."""
    from control_msgs.msg import JointTolerance

    return [JointTolerance(name=name, position=float(position), velocity=float(velocity)) for name in names]


@dataclass
class GoalRun:
    """One goal as the client saw it: acceptance, feedback, result and wall times."""

    accepted: bool = None
    status: int = None
    result: object = None
    feedback: list = field(default_factory=list)
    sent_at: float = 0.0
    accepted_at: float = None
    result_at: float = None
    handle: object = None
    request_result: object = None
    done: threading.Event = field(default_factory=threading.Event)
    accepted_event: threading.Event = field(default_factory=threading.Event)

    @property
    def accept_round_trip_ms(self):
        return 1000.0 * (self.accepted_at - self.sent_at)

    @property
    def result_round_trip_ms(self):
        return 1000.0 * (self.result_at - self.sent_at)

    def wait(self, timeout=120.0):
        """Wait for the result. A result request sent while the server had not yet matched this client's
        response reader is lost (DDS): once the goal's status says it ended, ask again every 2 s."""
        deadline = time.monotonic() + timeout
        asked_again = time.monotonic()
        while not self.done.wait(0.25):
            now = time.monotonic()
            if now > deadline:
                raise TimeoutError(f"no result of the FollowJointTrajectory goal within {timeout} s")
            handle = self.handle
            if handle is not None and handle.accepted and handle.status in TERMINAL and now > asked_again + 2.0:
                asked_again = now
                self.request_result()
        return self



class TrajectoryClient:
    """An ActionClient on the client node (spun by its own thread, see ros_harness.RosClient).

    It lives as long as that node (destroyed with it, after its executor has stopped: destroying an
    action client while the executor waits on it makes rclpy fail).
    """

    def __init__(self, client, action=ACTION):
        from control_msgs.action import FollowJointTrajectory
        from rclpy.action import ActionClient

        from dexter_common import topics

        self.type = FollowJointTrajectory
        self.ros = client
        self.action = action
        # Feedback comes at 50 Hz of sim time, several hundred per wall second in fast mode: keep up to 100.
        self.client = ActionClient(client.node, FollowJointTrajectory, action, feedback_sub_qos_profile=topics.STATUS)
        # Every feedback message the server publishes, as a subscriber of its own sees them: rclpy's client
        # forgets a goal's feedback callback once the result is in, and on a loaded machine the feedback
        # topic can lag the result service, so run.feedback may miss the last messages.
        self.published = client.collect(FollowJointTrajectory.Impl.FeedbackMessage, f"{action}/_action/feedback",
                                        depth=100000)
        if not self.client.wait_for_server(timeout_sec=60.0):
            raise TimeoutError(f"no action server {action}")

    def feedback_of(self, run):
        """The feedback published for the goal of ``run`` (all of it, see ``published``), in order."""
        if run.handle is None:
            return []
        uuid = bytes(run.handle.goal_id.uuid)
        return [m.feedback for m in list(self.published) if bytes(m.goal_id.uuid) == uuid]

    def goal(self, trajectory, path_tolerance=(), goal_tolerance=(), goal_time_tolerance=0.0):
        """A goal message; ``goal_time_tolerance`` in s (-1 = no limit)."""
        return self.type.Goal(trajectory=trajectory, path_tolerance=list(path_tolerance),
                              goal_tolerance=list(goal_tolerance),
                              goal_time_tolerance=duration_msg(goal_time_tolerance))

    def send(self, goal):
        """Send ``goal``; returns a :class:`GoalRun` that fills in as answers arrive."""
        run = GoalRun(sent_at=time.monotonic())

        def on_result(future):
            wrapped = future.result()
            if run.done.is_set():
                return
            run.status, run.result, run.result_at = wrapped.status, wrapped.result, time.monotonic()
            run.done.set()

        def on_goal(future):
            handle = future.result()
            run.accepted, run.accepted_at, run.handle = handle.accepted, time.monotonic(), handle
            run.request_result = lambda: self.ros.in_spin_thread(handle.get_result_async).add_done_callback(on_result)
            run.accepted_event.set()
            if handle.accepted:
                run.request_result()
            else:
                run.done.set()

        self.ros.in_spin_thread(lambda: self.client.send_goal_async(
            goal, feedback_callback=lambda m: run.feedback.append(m.feedback))).add_done_callback(on_goal)
        return run

    def cancel(self, run, timeout=30.0):
        """Ask to cancel the goal of ``run``; returns the cancel response."""
        if not run.accepted_event.wait(timeout):
            raise TimeoutError("the goal was never answered")
        done = threading.Event()
        box = {}

        def on_cancel(future):
            box["response"] = future.result()
            done.set()

        self.ros.in_spin_thread(run.handle.cancel_goal_async).add_done_callback(on_cancel)
        if not done.wait(timeout):
            raise TimeoutError("no answer to the cancel request")
        return box["response"]
