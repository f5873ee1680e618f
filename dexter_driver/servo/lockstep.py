"""Fast mode's lockstep rule: at which states the servo loop waits for the controller's command.

In fast mode the simulation runs as fast as the machine allows, so the closed
loop must not depend on that speed: after publishing a state the servo loop
waits for the command answering it while the controller owes one. The
controller owes a command to every state of an accepted motion from the first
state after its request, and to the state at which it ends a motion (succeeded
or aborted: its final hold). It owes nothing once the watchdog has tripped on
the motion (its commands are lost; the core brakes to a stop on its own), nor a
final hold for a motion no controller accepted.

Whether a final hold is still owed, and whether a motion's commands are lost,
is the motion lifecycle's to say (the command gate asks it the same); the rule
adds the motion book's running motion and its request. No ROS in it; tested on
its own.
"""

from dexter_common.conversions import stamp_to_ns


class LockstepRule:
    """Whether the controller owes the newest state a command.

    Parameters
    ----------
    book : dexter_driver.motions.motion.MotionBook
        The motion book.
    lifecycle : dexter_driver.hardware.lifecycle.MotionLifecycle
        How the motions ended (final holds applied, watchdog trips).
    """

    def __init__(self, book, lifecycle):
        self.book, self.lifecycle = book, lifecycle

    def owed(self, stamp_ns):
        """True when the controller owes the state stamped ``stamp_ns`` (ns) a command: the loop waits for it."""
        if not self.commanded() or self.commands_lost():
            return False
        return not self.starts_after(stamp_ns) or self.lifecycle.final_hold_owed()

    def commanded(self):
        """True while the controller commands the arm: a motion runs, or one has just ended with a status
        after which the controller sends a final hold not yet applied (the status and the hold travel on
        different topics, in either order)."""
        return self.book.lockstep_active() or self.lifecycle.final_hold_owed()

    def commands_lost(self):
        """True when the watchdog tripped on the motion that runs. A trip of an earlier motion says nothing
        about this one: its states are owed their commands."""
        return self.lifecycle.commands_lost(self.book.active_id())

    def starts_after(self, stamp_ns):
        """True when the running motion's request carries the state stamped ``stamp_ns`` (or a later one):
        the controller starts a motion at the first state after its request and owes this one no command.
        (The request may carry the very state the loop has just published: one read while the loop was
        between publishing it and looking for a motion, or while it waited there for the final hold of the
        motion before, which it still waits for.)"""
        current = self.book.current()
        return current is not None and current[1] is not None and stamp_to_ns(current[1].stamp) >= stamp_ns
