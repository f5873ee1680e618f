"""The controller's ``joint_command`` to the driver, made from the tracker's command (no rclpy)."""

from dexter_common.conversions import float_array
from dexter_interfaces.msg import JointCommand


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
