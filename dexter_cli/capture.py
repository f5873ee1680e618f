"""Recording topics as serialized (CDR) messages, for ``dexter record`` and ``dexter plot``.

A node of its own (in the command's context) that no executor spins: a thread
waits on a wait set of its raw subscriptions and takes every message that is
ready, so that a recording keeps up with the fast-mode suite (joint_states at
several hundred messages per second) where executor callbacks would not.
Topics that do not exist yet are subscribed when they appear. The QoS of each
subscription adapts to the publishers' offers, as rosbag2 does: reliable if
all publishers are, transient local if all are (latched messages such as
``/tf_static`` are then received too).
"""

import contextlib
import importlib
import threading
import time
from dataclasses import dataclass, field

import yaml

#: Wall seconds between looks for wanted topics that have no publisher yet.
DISCOVERY_PERIOD_S = 0.5
#: Reader history: a deep queue so that a slow moment of this process drops nothing.
READER_DEPTH = 1000


@dataclass
class Channel:
    """A recorded topic: its type, the publishers' QoS (rosbag2 YAML) and type hash."""

    topic: str
    type_name: str
    offered_qos: str
    type_hash: str
    subscription: object = field(default=None, repr=False)
    single_publisher: bool = True
    last_sequence: int = None
    lost: int = 0


@dataclass
class Message:
    """One received message: topic, CDR bytes, receive and source times (ns since the epoch)."""

    topic: str
    data: bytes
    log_time_ns: int
    publish_time_ns: int


def message_class(type_name):
    """Python class of ``pkg/msg/Name`` (ImportError/AttributeError when not installed)."""
    package, kind, name = type_name.split("/")
    return getattr(importlib.import_module(f"{package}.{kind}"), name)


def _duration_yaml(duration):
    sec, nsec = divmod(int(duration.nanoseconds), 1_000_000_000)
    return {"sec": sec, "nsec": nsec}


def offered_qos_yaml(endpoints):
    """The publishers' QoS profiles in rosbag2's YAML form (string policies, metadata version 9)."""
    from rclpy.qos import DurabilityPolicy, HistoryPolicy, LivelinessPolicy, ReliabilityPolicy

    profiles = []
    for info in endpoints:
        q = info.qos_profile
        profiles.append({
            "history": HistoryPolicy(q.history).name.lower(),
            "depth": int(q.depth),
            "reliability": ReliabilityPolicy(q.reliability).name.lower(),
            "durability": DurabilityPolicy(q.durability).name.lower(),
            "deadline": _duration_yaml(q.deadline),
            "lifespan": _duration_yaml(q.lifespan),
            "liveliness": LivelinessPolicy(q.liveliness).name.lower(),
            "liveliness_lease_duration": _duration_yaml(q.liveliness_lease_duration),
            "avoid_ros_namespace_conventions": bool(q.avoid_ros_namespace_conventions),
        })
    return yaml.safe_dump(profiles, sort_keys=False)


def request_qos(endpoints):
    """Subscription QoS compatible with every publisher of a topic (rosbag2's adaptation)."""
    from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy

    reliable = all(ReliabilityPolicy(e.qos_profile.reliability) == ReliabilityPolicy.RELIABLE for e in endpoints)
    latched = all(DurabilityPolicy(e.qos_profile.durability) == DurabilityPolicy.TRANSIENT_LOCAL for e in endpoints)
    return QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=READER_DEPTH,
                      reliability=ReliabilityPolicy.RELIABLE if reliable else ReliabilityPolicy.BEST_EFFORT,
                      durability=DurabilityPolicy.TRANSIENT_LOCAL if latched else DurabilityPolicy.VOLATILE)


class Capture:
    """Records the wanted topics (absolute names) from :meth:`start` to :meth:`stop`.

    Parameters
    ----------
    session : dexter_cli.session.Session
        Gives the context; the capture node is its own.
    topics : list of str
        Absolute topic names; those without a publisher are looked for again every
        ``DISCOVERY_PERIOD_S``.
    """

    def __init__(self, session, topics):
        import rclpy

        self.context = session.context
        self.node = rclpy.create_node(f"{session.node.get_name()}_capture", context=self.context)
        self.wanted = list(dict.fromkeys(topics))
        self.channels = {}
        self.messages = []
        self.skipped = {}
        self._lock = threading.Lock()
        self._running = False
        self._thread = None

    def start(self):
        """Subscribe to the topics that exist and start taking messages."""
        self._discover()
        self._running = True
        self._thread = threading.Thread(target=self._loop, name="dexter-capture", daemon=True)
        self._thread.start()

    def stop(self):
        """Stop taking messages; returns them (in arrival order)."""
        self._running = False
        if self._thread is not None:
            self._thread.join(timeout=5.0)
        self._take_all()
        for channel in self.channels.values():
            if channel.single_publisher and len(self.node.get_publishers_info_by_topic(channel.topic)) > 1:
                channel.lost = 0  # another publisher joined: the sequence numbers say nothing
            self.node.destroy_subscription(channel.subscription)
        self.node.destroy_node()
        return self.messages

    def losses(self):
        """topic -> messages lost in transport (single-publisher topics only), where any were."""
        return {t: c.lost for t, c in self.channels.items() if c.lost}

    def count(self, topic):
        """Messages received so far on ``topic``."""
        with self._lock:
            return sum(1 for m in self.messages if m.topic == topic)

    def wait_matched(self, timeout):
        """Wait until every subscription is matched with every publisher of its topic in the graph; True if so.

        A message published before its publisher and this subscription have matched is not received:
        a command run during the capture starts after this.
        """
        deadline = time.monotonic() + timeout
        while time.monotonic() < deadline:
            if all(c.subscription.get_publisher_count() >= len(self.node.get_publishers_info_by_topic(c.topic))
                   for c in list(self.channels.values())):
                return True
            time.sleep(0.02)
        return False

    def wait_for(self, topic, timeout):
        """Wait until a message of ``topic`` arrived (True) or ``timeout`` wall seconds passed."""
        deadline = time.monotonic() + timeout
        while time.monotonic() < deadline:
            with self._lock:
                if any(m.topic == topic for m in reversed(self.messages)):
                    return True
            time.sleep(0.02)
        return False

    # --- thread ------------------------------------------------------------------

    def _discover(self):
        """Subscribe to every wanted topic that now has a publisher."""
        known = dict(self.node.get_topic_names_and_types())
        for topic in self.wanted:
            if topic in self.channels or topic in self.skipped or topic not in known:
                continue
            endpoints = self.node.get_publishers_info_by_topic(topic)
            if not endpoints:
                continue
            type_name = known[topic][0]
            try:
                cls = message_class(type_name)
            except (ImportError, AttributeError, ValueError):
                self.skipped[topic] = f"type {type_name} is not installed here"
                continue
            subscription = self.node.create_subscription(cls, topic, lambda _: None, request_qos(endpoints),
                                                         raw=True)
            self.channels[topic] = Channel(topic, type_name, offered_qos_yaml(endpoints),
                                           str(endpoints[0].topic_type_hash), subscription,
                                           single_publisher=len(endpoints) == 1)

    def _take_all(self):
        for channel in list(self.channels.values()):
            sub = channel.subscription
            while True:
                with sub.handle:
                    taken = sub.handle.take_message(sub.msg_type, True)
                if taken is None:
                    break
                data, info = taken
                message = Message(channel.topic, data, int(info["received_timestamp"]),
                                  int(info["source_timestamp"]))
                self._count_gap(channel, info.get("publication_sequence_number"))
                with self._lock:
                    self.messages.append(message)

    def _count_gap(self, channel, sequence):
        """Count messages of a single-publisher topic that never arrived (a gap in its sequence numbers).

        They were lost before this process got them: a reliable publisher keeps only its last few
        messages (history depth) for a reader that is starved of CPU long enough.
        """
        if sequence is None or channel.single_publisher is False:
            return
        if channel.last_sequence is not None and sequence > channel.last_sequence + 1:
            channel.lost += sequence - channel.last_sequence - 1
        channel.last_sequence = sequence

    def _loop(self):
        from rclpy.impl.implementation_singleton import rclpy_implementation

        wait_set, members = None, ()
        next_discovery = time.monotonic() + DISCOVERY_PERIOD_S
        while self._running:
            if time.monotonic() >= next_discovery:
                if len(self.channels) + len(self.skipped) < len(self.wanted):
                    self._discover()
                next_discovery = time.monotonic() + DISCOVERY_PERIOD_S
            subs = [c.subscription for c in self.channels.values()]
            if not subs:
                time.sleep(0.05)
                continue
            if wait_set is None or len(members) != len(subs):
                wait_set = rclpy_implementation.WaitSet(len(subs), 0, 0, 0, 0, 0, self.context.handle)
                members = tuple(subs)
            with contextlib.ExitStack() as held:  # the handles stay valid while waited on
                held.enter_context(self.context.handle)
                wait_set.clear_entities()
                for sub in members:
                    held.enter_context(sub.handle)
                    wait_set.add_subscription(sub.handle)
                wait_set.wait(50_000_000)
            self._take_all()
