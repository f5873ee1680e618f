"""Fast mode's lockstep rule: at which states the servo loop waits for the controller's command.

In fast mode the simulation runs as fast as the machine allows, so the closed
loop must not depend on that speed: after publishing a state the servo loop
waits for the command answering it while the controller owes one. The
controller owes a command to every state of an accepted motion from the first
state after its request, and to the state at which it ends a motion (succeeded
or aborted: its final hold). It owes nothing once the watchdog has tripped on
the motion (its commands are lost; the core brakes to a stop on its own), nor a
final hold for a motion no controller accepted.

The rule reads the motion book, the command gate and the core; it has no ROS
in it and is tested on its own.
"""

from dexter_common.conversions import stamp_to_ns
from dexter_model.motion_state import MotionState


class LockstepRule:
    """Whether the controller owes the newest state a command.

    Parameters
    ----------
    book : dexter_driver.motion.MotionBook
        The motion book.
    gate : dexter_driver.command_gate.CommandGate
        Its ``last_final_hold``: the motion whose final hold was applied (or given up on) last.
    core : dexter_driver.hardware.core.DriverCore
        Its ``tripped_motion``: the motion whose watchdog tripped last.
    """

    def __init__(self, book, gate, core):
        self.book, self.gate, self.core = book, gate, core

    def owed(self, stamp_ns):
        """True when the controller owes the state stamped ``stamp_ns`` (ns) a command: the loop waits for it."""
        if not self.commanded() or self.commands_lost():
            return False
        return not self.starts_after(stamp_ns) or self.final_hold_owed()

    def commanded(self):
        """True while the controller commands the arm: a motion runs, or one has just ended with a status
        after which the controller sends a final hold not yet applied (the status and the hold travel on
        different topics, in either order)."""
        return self.book.lockstep_active() or self.final_hold_owed()

    def commands_lost(self):
        """True when the watchdog tripped on the motion that runs. A trip of an earlier motion says nothing
        about this one: its states are owed their commands."""
        tripped = self.core.tripped_motion
        return tripped != 0 and tripped == self.book.active_id()

    def starts_after(self, stamp_ns):
        """True when the running motion's request carries the state stamped ``stamp_ns`` (or a later one):
        the controller starts a motion at the first state after its request and owes this one no command.
        (The request may carry the very state the loop has just published: one read while the loop was
        between publishing it and looking for a motion, or while it waited there for the final hold of the
        motion before, which it still waits for.)"""
        current = self.book.current()
        return current is not None and current[1] is not None and stamp_to_ns(current[1].stamp) >= stamp_ns

    def final_hold_owed(self):
        """True while the motion that ended last (succeeded or aborted, after a controller had accepted it)
        has not had its final hold applied. A motion that ended before anyone accepted it (no answer in
        time) was never commanded: no hold is owed for it."""
        closed, state, accepted = self.book.last_closed()
        return (accepted and state in (MotionState.SUCCEEDED, MotionState.ABORTED)
                and closed not in (self.gate.last_final_hold, self.core.tripped_motion))
