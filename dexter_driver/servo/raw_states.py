"""``joint_states`` and ``/clock`` serialised by the servo loop itself, published as raw bytes.

rclpy's ``publish`` of a message object converts it field by field to its C
form, names included, then serialises it: about 13 us per ``JointState`` and 7
per ``Clock`` on the machines here, a sixth of the servo loop's whole cycle.
Only the stamp and three arrays of eight doubles change from one state to the
next, so the loop fills them into a serialised template instead and publishes
the bytes (``Publisher.publish`` takes a serialised message): 2 to 3 us each.

The template is the CDR that ``rclpy.serialization`` makes of a message with
this arm's joint names and sentinel values; the offsets of the stamp and of the
arrays are found in it, not assumed, and ``test/test_raw_states.py`` checks the
bytes against ``serialize_message`` of the same message.
"""

import struct

from rclpy.serialization import serialize_message
from rosgraph_msgs.msg import Clock
from sensor_msgs.msg import JointState

#: CDR encapsulation header of little-endian plain CDR (the byte order the offsets below assume).
_CDR_LE = b"\x00\x01"
#: Sentinels of the template's arrays: values no real state repeats eight times over.
_SENTINELS = (1.0e300, -2.0e300, 3.0e299)


def _stamp_offset(template):
    """Offset of ``header.stamp`` (or ``clock``): the first field, right after the 4-byte encapsulation."""
    if template[:2] != _CDR_LE:
        raise ValueError(f"serialised messages are not little-endian CDR here (header {template[:4].hex()})")
    return 4


class JointStateBytes:
    """Serialised ``sensor_msgs/JointState`` messages of one arm.

    Parameters
    ----------
    names : sequence of str
        Joint names, in the order of the values.
    frame_id : str
        ``header.frame_id`` (empty, as the driver's).
    """

    def __init__(self, names, frame_id=""):
        self.n = len(names)
        msg = JointState(name=list(names))
        msg.header.frame_id = frame_id
        msg.position, msg.velocity, msg.effort = ([value] * self.n for value in _SENTINELS)
        self._buffer = bytearray(serialize_message(msg))
        self._stamp = _stamp_offset(self._buffer)
        self._arrays = struct.Struct(f"<{self.n}d")
        self._offsets = []
        for value in _SENTINELS:
            packed = self._arrays.pack(*[value] * self.n)
            offset = self._buffer.find(packed)
            if offset < 0 or self._buffer.find(packed, offset + 1) >= 0:
                raise ValueError("the serialised JointState template does not hold its arrays where expected")
            self._offsets.append(offset)

    def pack(self, sec, nanosec, position, velocity, effort):
        """The serialised message of one state: stamp (s, ns) and the three arrays (n floats each)."""
        buffer, arrays = self._buffer, self._arrays
        struct.pack_into("<iI", buffer, self._stamp, sec, nanosec)
        arrays.pack_into(buffer, self._offsets[0], *position)
        arrays.pack_into(buffer, self._offsets[1], *velocity)
        arrays.pack_into(buffer, self._offsets[2], *effort)
        return bytes(buffer)


class ClockBytes:
    """Serialised ``rosgraph_msgs/Clock`` messages."""

    def __init__(self):
        self._buffer = bytearray(serialize_message(Clock()))
        self._stamp = _stamp_offset(self._buffer)

    def pack(self, sec, nanosec):
        """The serialised message of the time ``sec`` s + ``nanosec`` ns."""
        struct.pack_into("<iI", self._buffer, self._stamp, sec, nanosec)
        return bytes(self._buffer)
