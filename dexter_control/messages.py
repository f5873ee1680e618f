"""The controller's ``joint_command`` to the driver, made from the tracker's command (no rclpy): as a message
or as its serialised bytes."""

import struct

import numpy as np

from dexter_common.conversions import float_array
from dexter_interfaces.msg import JointCommand

#: Encapsulation header of little-endian plain CDR, as rclpy serialises here.
_CDR_LE = b"\x00\x01\x00\x00"


def command_message(command, motion_id, stamp):
    """The ``joint_command`` of motion ``motion_id`` for a tracker :class:`~dexter_control.tracking.Command`
    answering the joint state stamped ``stamp`` (``builtin_interfaces/Time``: the driver applies only a command
    that carries the stamp of a state it published)."""
    msg = JointCommand(motion_id=motion_id, stamp=stamp)
    if command.hold:
        msg.mode = JointCommand.MODE_HOLD
        if command.hold_position is not None:
            msg.position = command.hold_position.tolist()
    else:
        msg.mode = JointCommand.MODE_TRACK
        msg.sample_times = float_array(command.sample_times)
        msg.position = float_array(command.position)
        msg.velocity = float_array(command.velocity)
        msg.effort = float_array(command.effort)
    return msg


class CommandBytes:
    """Serialised ``joint_command`` messages, made here and published as raw bytes.

    rclpy's ``publish`` of a :func:`command_message` converts its four float64 arrays (the horizon, some
    270 values) field by field to their C form and then serialises them: the largest part of the
    controller's work per state. The CDR is simple enough to write directly (little-endian plain CDR:
    each sequence a uint32 count aligned to 4, doubles aligned to 8 from the end of the 4-byte
    encapsulation header); ``test/test_control_messages.py`` checks the bytes against ``serialize_message``
    of :func:`command_message`.
    """

    _HEAD = struct.Struct("<iIIB")

    def pack(self, command, motion_id, sec, nanosec):
        """The serialised ``joint_command`` of :func:`command_message` for a state stamped ``sec`` s + ``nanosec``
        ns."""
        if command.hold:
            mode = JointCommand.MODE_HOLD
            arrays = (None, command.hold_position, None, None)
        else:
            mode = JointCommand.MODE_TRACK
            arrays = (command.sample_times, command.position, command.velocity, command.effort)
        out = bytearray(_CDR_LE)
        out += self._HEAD.pack(sec, nanosec, motion_id, mode)
        for values in arrays:
            data = b"" if values is None else np.ascontiguousarray(values, dtype="<f8").tobytes()
            out += bytes(-(len(out) - 4) % 4)
            out += struct.pack("<I", len(data) // 8)
            if data:
                out += bytes(-(len(out) - 4) % 8)
                out += data
        return bytes(out)
