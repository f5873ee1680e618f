"""The three nodes of the suite as subprocesses, and the moves tests and benchmarks make with them."""

import time

import numpy as np

from .client import stamp_s, wait_until
from .processes import NodeProcess, child_pids, command_line, rss_bytes

NAMESPACE = "/dexter"


class Suite:
    """Driver (fast mode), planner and controller started from their console scripts.

    Parameters
    ----------
    driver_params, controller_params : dict, optional
        ROS parameters of the driver (``mode: fast`` unless given) and of the controller.
    planner, controller : bool
        Start the planner / the controller.
    """

    #: How many suites this interpreter started (the test session's summary prints it).
    starts = 0

    def __init__(self, driver_params=None, planner=True, controller=True, controller_params=None):
        params = {"mode": "fast"}
        params.update(driver_params or {})
        self.nodes = {"driver": NodeProcess("dexter_driver", params)}
        if planner:
            self.nodes["planner"] = NodeProcess("dexter_planner")
        if controller:
            self.nodes["controller"] = NodeProcess("dexter_controller", controller_params)
        Suite.starts += 1

    def output(self):
        """The logs of every node, each under its name."""
        return "\n".join(f"--- {name}\n{node.output()}" for name, node in self.nodes.items())

    def dead(self):
        """Names of the nodes that have exited."""
        return [name for name, node in self.nodes.items() if not node.alive()]

    def wait_ready(self, client, timeout=60.0):
        """Until the driver answers a read and the client sees the planner's and the controller's subscriptions.

        The driver itself may take a little longer to see them: :func:`move_arm_q` asks again then.
        """
        from dexter_interfaces.srv import ReadArmQ

        client.call_until_answered(ReadArmQ, f"{NAMESPACE}/read_arm_q", timeout=timeout)
        topics = {"planner": "motion_request", "controller": "planned_trajectory"}
        for name, topic in topics.items():
            if name not in self.nodes:
                continue
            wait_until(lambda: client.node.count_subscribers(f"{NAMESPACE}/{topic}") > 0 or self.dead(), timeout,
                       what=f"the {name}'s subscription to {topic}")
            if self.dead():
                raise RuntimeError(f"node(s) exited during start-up: {self.dead()}\n{self.output()}")

    def process_ids(self):
        """``{name: pid}`` of every node process, and of the driver's read server as ``read_server``."""
        pids = {name: node.pid for name, node in self.nodes.items()}
        for pid in child_pids(self.nodes["driver"].pid):
            if "dexter_driver.reads.read_server" in command_line(pid):
                pids["read_server"] = pid
        return pids

    def rss(self):
        """``{name: resident set size in bytes}`` of every process of :meth:`process_ids` (NaN: gone)."""
        return {name: rss_bytes(pid) for name, pid in self.process_ids().items()}

    def stop(self):
        """Stop every node; returns ``{name: exit code}``."""
        return {name: node.stop() for name, node in self.nodes.items()}


def wait_ready(client, controller=True, timeout=30.0):
    """Until the driver answers a read and the planner (and the controller) subscribe, for a suite started
    elsewhere (:meth:`Suite.wait_ready` for one of this module)."""
    from dexter_interfaces.srv import ReadArmQ

    client.call_until_answered(ReadArmQ, f"{NAMESPACE}/read_arm_q", timeout=timeout)
    wait_until(lambda: client.node.count_subscribers(f"{NAMESPACE}/motion_request") > 0, timeout, what="planner")
    if controller:
        wait_until(lambda: client.node.count_subscribers(f"{NAMESPACE}/planned_trajectory") > 0, timeout,
                   what="controller")


def move_arm_q(client, q_deg, velocity=1.0, wait=True, discovery_timeout=10.0, timeout=120.0):
    """``move_arm_q``; while the driver has not yet discovered the planner or controller, ask again.

    Parameters
    ----------
    client : dexter_testing.client.RosClient
    q_deg : sequence of float
        Goal, deg.
    velocity : float
        Ratio of the maximum velocity, (0, 1].
    wait : bool
        Answer at the end of the motion (else when it is accepted).
    discovery_timeout : float
        Wall seconds during which a "not running" answer is retried (discovery, not correctness).
    timeout : float
        Wall seconds for one call.
    """
    from dexter_interfaces.srv import MoveArmQ

    request = MoveArmQ.Request(q=[float(v) for v in q_deg], velocity=float(velocity), wait=wait)
    deadline = time.monotonic() + discovery_timeout
    while True:
        response = client.call(MoveArmQ, f"{NAMESPACE}/move_arm_q", request, timeout=timeout)
        if "not running" not in response.message or time.monotonic() > deadline:
            return response
        time.sleep(0.2)


def move_arm_c(client, p, elbow_deg, velocity=0.5, wait=True, timeout=120.0):
    """``move_arm_c``: a straight line to the pose ``p`` (mm, Z-Y-Z deg) with the elbow angle ``elbow_deg``
    (deg), inverse kinematics on all 8 joints; returns the response. ``velocity``: ratio of the maximum
    Cartesian speed, (0, 1]; ``wait``: answer at the end of the motion; ``timeout``: wall s for the call."""
    from dexter_interfaces.srv import MoveArmC

    request = MoveArmC.Request(p=[float(v) for v in p], elbow=float(elbow_deg), velocity=float(velocity), wait=wait)
    return client.call(MoveArmC, f"{NAMESPACE}/move_arm_c", request, timeout=timeout)


def move_arm_c7(client, p, elbow_deg, j0_deg, velocity=0.5, wait=True, timeout=120.0):
    """``move_arm_c7``: as :func:`move_arm_c`, with J0 driven to ``j0_deg`` (deg) and the inverse kinematics on
    J1..J7; returns the response."""
    from dexter_interfaces.srv import MoveArmC7

    request = MoveArmC7.Request(p=[float(v) for v in p], elbow=float(elbow_deg), j0=float(j0_deg),
                                velocity=float(velocity), wait=wait)
    return client.call(MoveArmC7, f"{NAMESPACE}/move_arm_c7", request, timeout=timeout)


def motion_statuses(client, timeout=30.0):
    """Every motion_status from now on (a list being filled), once the subscription has matched the
    planner's and the controller's publishers."""
    from dexter_common import topics
    from dexter_interfaces.msg import MotionStatus

    received = []
    subscription = client.node.create_subscription(MotionStatus, f"{NAMESPACE}/{topics.MOTION_STATUS}",
                                                   received.append, topics.STATUS)
    wait_until(lambda: subscription.get_publisher_count() >= 2, timeout, what="motion_status publishers matched")
    return received


def ended(statuses, state, timeout=30.0):
    """The last motion_status of ``state`` among ``statuses`` (a list being filled), waited for: it may come
    after the service's or the action's answer. Its stamp is the sim time the motion ended at."""
    wait_until(lambda: any(s.state == state for s in statuses), timeout, what=f"a status {state}")
    return [s for s in statuses if s.state == state][-1]


def held(states, after_s=0.0, joints=slice(None), tolerance_deg=0.01, rest_s=0.5, hold_s=1.0, timeout=60.0):
    """Wait for the arm at rest, then ``hold_s`` s more of sim time; the positions (rad) from ``rest_s``
    before the rest to the newest state received.

    At rest: the ``joints`` moved less than ``tolerance_deg`` over the newest ``rest_s`` of sim time of
    ``states`` (a list of ``JointState`` being filled), the newest later than ``after_s``. Judged on the
    states received, not on when a status came: on a loaded machine a client's joint_states lag.
    """
    def spread_deg(seconds):
        last = stamp_s(states[-1])
        recent = np.array([m.position for m in list(states) if stamp_s(m) > last - seconds])
        return float(np.degrees(np.ptp(recent[:, joints], axis=0)).max())

    wait_until(lambda: states and stamp_s(states[-1]) > after_s and spread_deg(rest_s) < tolerance_deg, timeout,
               what="the arm at rest")
    rest_at = stamp_s(states[-1])
    wait_until(lambda: stamp_s(states[-1]) > rest_at + hold_s, timeout, what=f"{hold_s} s of sim time at rest")
    return np.array([m.position for m in list(states) if stamp_s(m) > rest_at - rest_s])


def read_q(client, ns=NAMESPACE):
    """The measured joint angles from ``read_arm_q``, deg (numpy array)."""
    from dexter_interfaces.srv import ReadArmQ

    return np.array(client.call(ReadArmQ, f"{ns}/read_arm_q").q)


def read_c(client, ns=NAMESPACE):
    """``(p, elbow)`` from ``read_arm_c``: the pose (mm, deg; numpy array) and the elbow angle, deg."""
    from dexter_interfaces.srv import ReadArmC

    r = client.call(ReadArmC, f"{ns}/read_arm_c")
    return np.array(r.p), r.elbow


def home_arm(client, home_deg, velocity=1.0):
    """Move the arm of a running suite to ``home_deg`` (deg); a motion left running is stopped first.

    Raises
    ------
    AssertionError
        The arm could not be brought home (with the driver's reason).
    """
    from std_srvs.srv import Trigger

    response = move_arm_q(client, home_deg, velocity)
    if not response.success and response.message.startswith("busy"):
        client.call(Trigger, f"{NAMESPACE}/stop")
        response = move_arm_q(client, home_deg, velocity)
    assert response.success, f"homing to {list(home_deg)} deg failed: {response.message}"
    return response


def servo_command(client, states, position, mode=None, times=(0.0,), velocity=None, timeout=30.0):
    """Publish a direct servo command (motion id 0, stamped with the latest state); returns the message.

    Parameters
    ----------
    client : dexter_testing.client.RosClient
    states : list
        The client's ``joint_states`` messages (the stamp of the last one is the command's).
    position : array_like
        Reference, rad: one sample (n,) or the horizon (len(times), n).
    mode : int, optional
        ``JointCommand.MODE_HOLD`` (default) or ``MODE_TRACK``.
    times : sequence of float
        Offsets of the horizon samples, s.
    velocity : array_like, optional
        Reference velocity, rad/s, shaped like ``position`` (default zeros).
    timeout : float
        Wall seconds to wait for the driver's subscription to match (a message sent before is lost).
    """
    from dexter_interfaces.msg import JointCommand

    position = np.asarray(position, dtype=float).ravel()
    msg = JointCommand(mode=JointCommand.MODE_HOLD if mode is None else mode, motion_id=0,
                       stamp=states[-1].header.stamp, sample_times=[float(t) for t in times],
                       position=position.tolist(),
                       velocity=(np.zeros(position.size) if velocity is None else np.ravel(velocity)).tolist(),
                       effort=[0.0] * position.size)
    publisher = client.publisher(JointCommand, f"{NAMESPACE}/joint_command")
    wait_until(lambda: publisher.get_subscription_count() > 0, timeout, what="the driver's joint_command subscription")
    publisher.publish(msg)
    return msg


def servo_to(client, states, position, tolerance_rad=np.radians(0.01), settle_s=0.1, timeout=60.0):
    """Hold ``position`` (rad) with direct servo commands and wait until the arm is there.

    For a driver running alone (no planner or controller). ``states`` is a list the client
    fills with ``joint_states``; the arm counts as there when every state of the last
    ``settle_s`` seconds of sim time is within ``tolerance_rad`` of ``position`` on every joint.
    """
    wait_until(lambda: states, timeout, what="joint_states")
    target = np.asarray(position, dtype=float)
    sent = [-float("inf")]

    def settled():
        # A command can be lost while new endpoints finish matching: send the (idempotent) hold again.
        if time.monotonic() > sent[0] + 1.0:
            servo_command(client, states, target)
            sent[0] = time.monotonic()
        end = stamp_s(states[-1])
        recent = [m.position for m in states[-400:] if stamp_s(m) >= end - settle_s]
        return (stamp_s(states[0]) <= end - settle_s
                and np.abs(np.asarray(recent) - target).max() <= tolerance_rad)

    wait_until(settled, timeout, what=f"the arm to settle at {np.degrees(target).round(3).tolist()} deg")
