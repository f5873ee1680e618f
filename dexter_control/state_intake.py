"""The controller's ``joint_states`` intake: a thread of its own takes each state from a wait set, no executor.

Each state the driver publishes is answered by a ``joint_command`` that the
driver, in fast mode, waits for. Through rclpy's executor every state costs a
hand-over (the executor's wait set rebuilt over every entity of the node, its
task machinery, then the callback): a third of a millisecond to two per state
on the machines here, as much as the whole state period allows at 10x real
time. So the subscription lives on a node of its own that no executor spins,
and this thread waits on it alone and calls back at once, as the driver's
servo loop takes ``joint_command`` (:mod:`dexter_common.rcl_wait`). The
controller node's other subscriptions and timers stay on its executor.

The states are taken as their serialised bytes and read here (:func:`read_joint_state`): rclpy's
conversion of a ``JointState`` to a Python message, names and all, costs some 50 us a state, the
three fields the controller reads a few.
"""

import struct
import threading
from dataclasses import dataclass

import numpy as np
import rclpy
from builtin_interfaces.msg import Time
from sensor_msgs.msg import JointState

from dexter_common import topics
from dexter_common.rcl_wait import EntityWaitSet, take_message

#: Name of the intake's own node, beside the controller's (same namespace).
INTAKE_NODE_NAME = "dexter_controller_states"
#: Longest wait for a state before the thread looks whether it is to stop, ns.
WAIT_NS = 50_000_000


@dataclass(frozen=True)
class StateSample:
    """What the controller reads of one ``joint_states`` message."""

    stamp: Time
    position: np.ndarray  # rad, as many as the message holds
    velocity: np.ndarray  # rad/s, as many as the message holds


_HEADER = struct.Struct("<iII")  # stamp (sec, nanosec), frame_id's length
_COUNT = struct.Struct("<I")


def read_joint_state(data):
    """The :class:`StateSample` of a serialised ``sensor_msgs/JointState`` (little-endian plain CDR).

    CDR aligns each field to its size from the end of the 4-byte encapsulation header: a sequence's
    uint32 count and a string's length to 4, doubles to 8.
    """
    if data[:2] != b"\x00\x01":
        raise ValueError(f"joint_states is not little-endian CDR here (header {bytes(data[:4]).hex()})")
    sec, nanosec, length = _HEADER.unpack_from(data, 4)
    offset = 16 + length
    offset += -offset % 4
    (names,) = _COUNT.unpack_from(data, offset)
    offset += 4
    for _ in range(names):
        offset += -offset % 4
        (length,) = _COUNT.unpack_from(data, offset)
        offset += 4 + length
    arrays = []
    for _ in range(2):  # position, velocity (effort is not read)
        offset += -offset % 4
        (count,) = _COUNT.unpack_from(data, offset)
        offset += 4
        if count:
            offset += -(offset - 4) % 8
        arrays.append(np.frombuffer(data, dtype="<f8", count=count, offset=offset).astype(float))
        offset += 8 * count
    return StateSample(Time(sec=sec, nanosec=nanosec), *arrays)


class StateIntake:
    """Takes ``joint_states`` in a thread of its own and hands each message to ``on_state``.

    Parameters
    ----------
    node : rclpy.node.Node
        The controller node (context and namespace).
    on_state : callable
        Called with the :class:`StateSample` of each ``joint_states`` message taken, in this thread.
    """

    def __init__(self, node, on_state):
        self.context = node.context
        self.on_state = on_state
        self._node = rclpy.create_node(INTAKE_NODE_NAME, namespace=node.get_namespace(), context=node.context)
        self.subscription = self._node.create_subscription(JointState, topics.JOINT_STATES, on_state, 1,
                                                         raw=True)
        self._wait_set = EntityWaitSet(node.context, subscriptions=[self.subscription])
        self._running = True
        #: What stopped the thread on an error ("" while it runs or after a clean stop).
        self.failure = ""
        self._thread = threading.Thread(target=self._loop, name="joint-states", daemon=True)

    def start(self):
        """Start taking states."""
        self._thread.start()

    def publisher_count(self):
        """Publishers of ``joint_states`` matched by the subscription."""
        return self.subscription.get_publisher_count()

    def _loop(self):
        try:
            while self._running and self.context.ok():
                if not self._wait_set.wait(WAIT_NS):
                    continue
                data = take_message(self.subscription)
                while data is not None and self._running:
                    self.on_state(read_joint_state(data))
                    data = take_message(self.subscription)
        except Exception as error:  # noqa: BLE001 - a wait or take racing the shutdown is expected; anything else is not
            if self.context.ok() and self._running:
                # A controller that no longer answers states must not linger as if it did: stop the node, which
                # then exits 1 naming the error (dexter_common.runner reads ``failure``).
                self.failure = f"joint_states intake stopped: {type(error).__name__}: {error}"
                rclpy.try_shutdown(context=self.context)
                raise

    def close(self):
        """Stop the thread and destroy the intake's node."""
        self._running = False
        if self._thread.is_alive() and self._thread is not threading.current_thread():
            self._thread.join()
        self._node.destroy_node()
