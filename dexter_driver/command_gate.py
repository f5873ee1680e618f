"""Which ``joint_command`` messages reach the servo core, and what becomes of them.

Commands of the running motion are followed (and those of a motion it
replaced, until it is accepted); motion id 0 is a direct servo command,
accepted only while no motion runs. A command of any other motion
is stale (an old or foreign motion) and ignored. A command the core refuses
(non-finite, outside the limits) makes the arm hold.
"""

import numpy as np

from dexter_common.conversions import stamp_to_ns
from dexter_interfaces.msg import JointCommand


class CommandGate:
    """Applies joint commands to the servo core on behalf of the motion book.

    Parameters
    ----------
    core : dexter_driver.hardware.core.DriverCore
        The servo core.
    book : dexter_driver.motion.MotionBook
        The motion the commands must belong to.
    epoch_ns : int
        Wall-clock offset of the stamps (0 in fast mode), ns.
    warn : callable
        ``warn(text)`` for a refused command (throttled by the caller's logger).
    """

    def __init__(self, core, book, epoch_ns, warn):
        self.core = core
        self.book = book
        self.epoch_ns = int(epoch_ns)
        self.warn = warn
        self.n = core.n
        #: Newest stamp of any command seen, ns (the lockstep waits for the one answering a state).
        self.last_stamp_ns = -1

    def apply(self, msg):
        """Apply one ``joint_command`` message."""
        if self.book.follows(msg.motion_id):
            if msg.motion_id != 0:
                self.book.accept(msg.motion_id, "accepted by the controller (its first command arrived)")
            stamp_ns = stamp_to_ns(msg.stamp) - self.epoch_ns
            if msg.mode == JointCommand.MODE_HOLD:
                reason = self.core.hold(np.asarray(msg.position) if len(msg.position) == self.n else None)
            else:
                reason = self.core.command(stamp_ns * 1e-9, msg.sample_times, msg.position, msg.velocity,
                                           msg.effort, msg.motion_id)
            if reason:
                self.warn(f"joint_command refused: {reason}")
                self.core.hold()
        self.last_stamp_ns = max(self.last_stamp_ns, stamp_to_ns(msg.stamp))
