"""What every ``joint_states`` message must satisfy, and a monitor that checks every one received.

A message is wrong when a joint is outside its position limits, a position, velocity or
effort is not finite, an effort exceeds the joint's effort limit (the driver saturates at it),
or its names and values do not describe the robot's joints.
"""

import threading

import numpy as np

#: Relative slack on the effort limit: the driver saturates exactly at it, in floating point.
EFFORT_SLACK = 1e-9
#: Violations kept between two checks; the ones after that are only counted.
KEPT = 20


def joint_state_violations(model, msg):
    """Human-readable list of what is wrong with one JointState message (empty when nothing is).

    Parameters
    ----------
    model : dexter_model.RobotModel
        The robot: joint names, ``limits.lower`` / ``limits.upper`` (rad or m), ``limits.effort`` (N m).
    msg : sensor_msgs.msg.JointState
        Or any object with ``name``, ``position``, ``velocity`` and ``effort`` sequences.

    Returns
    -------
    list of str
    """
    names = list(msg.name)
    if sorted(names) != sorted(model.joint_names):
        return [f"joint names {names} are not the robot's {model.joint_names}"]
    order = None if names == model.joint_names else [names.index(name) for name in model.joint_names]
    problems = []
    values = {}
    for field in ("position", "velocity", "effort"):
        array = np.asarray(getattr(msg, field), dtype=float)
        if field == "position" or array.size:  # JointState allows empty velocity and effort
            if array.size != len(names):
                problems.append(f"{field} has {array.size} values for {len(names)} joints")
                continue
            values[field] = array if order is None else array[order]
    for field, array in values.items():
        bad = ~np.isfinite(array)
        problems += [f"{model.joint_names[j]} {field} is {array[j]} (not finite)" for j in np.flatnonzero(bad)]
    position = values.get("position")
    if position is not None:
        finite = np.where(np.isfinite(position), position, model.limits.lower)  # non-finite: reported above
        if np.any(finite < model.limits.lower) or np.any(finite > model.limits.upper):
            problems += [f"position {text}" for text in model.limit_violations(finite)]
    effort = values.get("effort")
    if effort is not None:
        over = np.isfinite(effort) & (np.abs(effort) > model.limits.effort * (1.0 + EFFORT_SLACK))
        problems += [f"{model.joint_names[j]} effort {effort[j]:.3f} N m beyond its limit "
                     f"+-{model.limits.effort[j]:.1f} N m" for j in np.flatnonzero(over)]
    return problems


class JointStateMonitor:
    """Subscribes to every ``sensor_msgs/JointState`` topic that appears and checks each message.

    Topics are looked for twice a second (wall time), so a driver started in another namespace is
    watched too, from its first seconds on.

    Parameters
    ----------
    model : dexter_model.RobotModel
        The robot whose limits apply.
    name : str
        Node name.
    context : rclpy.context.Context, optional
        Context of its node (default: the global one).
    """

    TYPE = "sensor_msgs/msg/JointState"

    def __init__(self, model, name="dexter_joint_state_monitor", context=None):
        from .client import RosClient

        self.model = model
        self._lock = threading.Lock()
        self._new = []            # (topic, stamp s, text) since the last take_new()
        self._more = 0            # violations since then beyond KEPT, only counted
        self.received = {}        # topic -> messages checked
        self._client = RosClient(name, context=context)
        self._subscribed = set()
        self._timer = self._client.node.create_timer(0.5, self._scan)

    def _scan(self):
        from rclpy.qos import QoSProfile, ReliabilityPolicy
        from sensor_msgs.msg import JointState

        for topic, types in self._client.node.get_topic_names_and_types():
            if self.TYPE in types and topic not in self._subscribed:
                self._subscribed.add(topic)
                self._client.node.create_subscription(
                    JointState, topic, lambda msg, topic=topic: self._check(topic, msg),
                    QoSProfile(depth=100, reliability=ReliabilityPolicy.RELIABLE))

    def _check(self, topic, msg):
        problems = joint_state_violations(self.model, msg)
        with self._lock:
            self.received[topic] = self.received.get(topic, 0) + 1
            if not problems:
                return
            if len(self._new) >= KEPT:
                self._more += 1
                return
            stamp = msg.header.stamp.sec + 1e-9 * msg.header.stamp.nanosec
            self._new.append((topic, stamp, "; ".join(problems)))

    def messages_on(self, topic):
        """How many messages of ``topic`` have been checked so far."""
        with self._lock:
            return self.received.get(topic, 0)

    def take_new(self):
        """What went wrong since the last call: ``(violations, more)``.

        ``violations`` lists the first :data:`KEPT` as ``(topic, stamp s, text)``; ``more`` counts the rest.
        """
        with self._lock:
            new, more = self._new, self._more
            self._new, self._more = [], 0
            return new, more

    @staticmethod
    def report(violations, more=0):
        """One text for what :meth:`take_new` returned."""
        lines = [f"{topic} at t = {stamp:.3f} s: {text}" for topic, stamp, text in violations]
        if more:
            lines.append(f"... and {more} more messages")
        return "joint_states left the robot's limits:\n  " + "\n  ".join(lines)

    def new_report(self):
        """The report of the violations received since the last check (:meth:`take_new`), or ""."""
        violations, more = self.take_new()
        return self.report(violations, more) if violations else ""

    def close(self):
        self._client.close()

