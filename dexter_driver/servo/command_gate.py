"""Which ``joint_command`` messages reach the servo core.

Anyone on the DDS domain can publish ``joint_command``. A command is applied
only when it could have come from the controller answering this driver:

- it belongs to the running motion, or to one a followed trajectory replaced until the new one
  is accepted (motion id 0, a direct servo command, only with ``allow_direct_commands`` and while
  no motion runs);
- its stamp is the stamp of a state this driver has published, newer than the
  newest command applied (no replay, no command from the future);
- the first sample of a motion's command lies within ``max_command_jump`` of the measured position
  (the controller aborts a motion whose tracking error passes its path tolerance, 2 deg by default;
  direct servo commands may step, that is what they are for);
- the servo core accepts it (finite, the right sizes, within the limits, of a motion that may still
  command the arm).

The controller's last command of a motion, its final hold, is applied after the motion's end too, once,
while the motion lifecycle says it is due (:meth:`~.hardware.lifecycle.MotionLifecycle.final_hold_due`).

Anything else is dropped and counted (``/diagnostics``); a dropped command
changes nothing: the running motion goes on (and if the genuine commands stop,
the core brakes to a controlled stop on its own).
"""

import numpy as np

from dexter_common.conversions import stamp_to_ns
from dexter_common.drops import DropReason
from dexter_common.topics import JOINT_COMMAND
from dexter_interfaces.msg import JointCommand


class CommandGate:
    """Applies joint commands to the servo core on behalf of the motion book.

    Parameters
    ----------
    core : dexter_driver.hardware.core.DriverCore
        The servo core.
    book : dexter_driver.motions.motion.MotionBook
        The motion the commands must belong to; it shares the core's motion lifecycle.
    epoch_ns : int
        Wall-clock offset of the stamps (0 in fast mode), ns.
    drops : dexter_common.drops.DropCounter
        Where dropped commands are counted.
    allow_direct_commands : bool
        Accept motion id 0 (a direct servo command) while no motion runs.
    max_jump : float
        Largest distance of a command's first sample from the measured position, rad.
    warn : callable
        ``warn(text)`` for a dropped command (throttled by the caller's logger).
    """

    def __init__(self, core, book, epoch_ns, drops, allow_direct_commands=False, max_jump=np.radians(5.0),
                 warn=lambda text: None):
        if book.lifecycle is not core.lifecycle:
            raise ValueError("the motion book and the servo core must share one motion lifecycle")
        self.core = core
        self.book = book
        self.lifecycle = core.lifecycle
        self.epoch_ns = int(epoch_ns)
        self.drops = drops
        self.allow_direct_commands = bool(allow_direct_commands)
        self.max_jump = float(max_jump)
        self.warn = warn
        self.n = core.n
        #: Stamp of the newest command applied, ns (the lockstep waits for the one answering a state).
        self.last_stamp_ns = -1
        #: Stamp of the newest state published, ns (set by the servo loop); no command may be newer.
        self.latest_state_ns = -1

    def restart_time(self):
        """Simulated time starts again from 0: no command or state of the old time line counts any more."""
        self.last_stamp_ns = self.latest_state_ns = -1

    def _drop(self, reason, detail=""):
        self.drops.drop(JOINT_COMMAND, reason, detail)
        self.warn(f"joint_command dropped: {reason.value}" + (f" ({detail})" if detail else ""))

    def _final_hold(self, motion_id):
        """True when a hold of ``motion_id``, a motion the book does not follow, is its final hold.

        The controller's last command of a motion (a hold at its end) may come after the motion's final
        status has been handled, even after the next motion's request (the client answered at that status
        asks at once): it is still that motion's, and holds until the next one is accepted.
        """
        return ((self.book.active_id() == 0 or self.book.has_pending())
                and self.lifecycle.final_hold_due(motion_id))

    def apply(self, msg):
        """Apply one ``joint_command`` message, or drop it; returns True when applied."""
        hold = msg.mode == JointCommand.MODE_HOLD
        # Whether the book follows the motion is asked first, and whether it ended only after: the executor
        # thread may close the motion between the two looks, and the book only moves on (running, closed,
        # the next one pending), so a hold that is no longer followed is then seen as the final hold it is.
        if not self.book.follows(msg.motion_id) and not (hold and self._final_hold(msg.motion_id)):
            self._drop(self.book.not_followed_reason(msg.motion_id),
                       f"motion {msg.motion_id}, running {self.book.active_id()}")
            return False
        if msg.motion_id == 0 and not self.allow_direct_commands:
            self._drop(DropReason.DIRECT_COMMANDS_OFF, "set allow_direct_commands:=true for servo tuning")
            return False
        stamp_ns = stamp_to_ns(msg.stamp)
        if stamp_ns <= self.last_stamp_ns:
            self._drop(DropReason.STALE_STAMP, f"{stamp_ns} ns, newest applied {self.last_stamp_ns} ns")
            return False
        if stamp_ns > self.latest_state_ns:
            self._drop(DropReason.FUTURE_STAMP, f"{stamp_ns} ns, newest state {self.latest_state_ns} ns")
            return False
        if msg.motion_id != 0 and len(msg.position) == self.n * max(1, len(msg.sample_times)) \
                and all(np.isfinite(msg.position[:self.n])):
            jump = np.abs(np.asarray(msg.position[:self.n]) - self.core.measurement().position)
            if jump.max() > self.max_jump:
                j = int(np.argmax(jump))
                self._drop(DropReason.JUMP, f"J{j} {np.degrees(jump[j]):.1f} deg from the measured position, "
                                            f"limit {np.degrees(self.max_jump):.1f} deg")
                return False
        if hold:
            refusal = self.core.hold(np.asarray(msg.position) if len(msg.position) == self.n else None,
                                     motion_id=msg.motion_id)
        else:
            refusal = self.core.command((stamp_ns - self.epoch_ns) * 1e-9, msg.sample_times, msg.position,
                                        msg.velocity, msg.effort, msg.motion_id)
        if refusal is not None:
            # An old motion's: one the driver ended or whose watchdog tripped after the book was asked (a stop
            # racing this command).
            self._drop(DropReason.OLD_MOTION if refusal.old_motion else DropReason.MALFORMED, refusal.text)
            return False
        self.last_stamp_ns = stamp_ns
        if msg.motion_id != 0:
            if hold:
                self.lifecycle.final_hold_applied(msg.motion_id)
            else:
                self.book.accept(msg.motion_id, "accepted by the controller (its first command arrived)")
        return True
