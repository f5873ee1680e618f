"""The driver's servo cycle without ROS: step, state, commands through the gate, lockstep.

Every control period steps the servo core (physics + PID); every
``decimation``-th period publishes the state measured at its start. The
commands answering a state go through the command gate to the core, which
applies them from the next step on. In fast mode the cycle then waits, as the
lockstep rule says, for the planner's answer to a pending request, for the
command answering the state, and after a motion's final hold for that motion's
end, so that the closed loop does not depend on the machine's speed.

The waiting itself is the caller's (:class:`Waits`): the driver node's servo
loop (:mod:`dexter_driver.servo.servo_loop`) waits on the wall clock and its
``joint_command`` wait set; the closed-loop harness
(:mod:`dexter_testing.closed_loop`) has the controller answer each state at once
and only advances a clock of its own.
"""

from enum import Enum
from typing import Protocol

from .lockstep import LockstepRule


class Lockstep(Enum):
    """How the lockstep at one state went."""

    #: The controller owed the state no command: no motion, one that starts after it, or commands lost.
    NOT_OWED = "not owed"
    #: The command answering it came (or the motion stopped being commanded while waiting).
    ANSWERED = "answered"
    #: No command answered it within ``lockstep_timeout``: stepped past it (a final hold is not waited for again).
    TIMED_OUT = "timed out"


class Waits(Protocol):
    """What the lockstep waits with."""

    #: False once the loop is closing: stop waiting.
    running: bool

    def now(self):
        """Seconds of the clock the timeouts run on."""

    def for_book(self, seconds):
        """Block until the motion book changes or ``seconds`` pass."""

    def for_command(self, seconds):
        """Block until a ``joint_command`` arrives or ``seconds`` pass."""

    def take(self):
        """Apply every ``joint_command`` that arrived, through the command gate."""


class ServoCycle:
    """The servo core, the command gate and the lockstep rule, run one control period at a time.

    Parameters
    ----------
    core : dexter_driver.hardware.core.DriverCore
        Stepped once a control period.
    book : dexter_driver.motions.motion.MotionBook
        Its pending and running motion (the book shares the core's motion lifecycle).
    gate : dexter_driver.servo.command_gate.CommandGate
        What every command answering a state goes through to the core.
    settings : dexter_driver.settings.DriverSettings
        Decimation and the lockstep's timeouts.
    epoch_ns : int
        Offset added to sim-time stamps (wall time at start in realtime mode, 0 in fast mode), ns.
    """

    def __init__(self, core, book, gate, settings, epoch_ns=0):
        self.core, self.book, self.gate = core, book, gate
        self.lifecycle = core.lifecycle
        self.rule = LockstepRule(book, core.lifecycle)
        #: Control steps per state publication.
        self.decimation = settings.decimation
        #: Wall s to wait for the command answering a state.
        self.lockstep_timeout = settings.lockstep_timeout
        #: Wall s the planner and controller have to answer a request (the budget of the other waits).
        self.response_timeout = settings.response_timeout
        self.epoch_ns = int(epoch_ns)

    def step(self):
        """Run one control period; returns its measurement, and True when its state is to be published."""
        m = self.core.step()
        return m, (self.core.steps - 1) % self.decimation == 0

    def published(self, m):
        """The state of measurement ``m`` goes out: commands may answer it from now on; returns its stamp, ns."""
        stamp_ns = self.epoch_ns + m.stamp_ns
        self.gate.latest_state_ns = stamp_ns
        return stamp_ns

    def lockstep(self, stamp_ns, waits):
        """Fast mode, after publishing the state stamped ``stamp_ns``: wait for the planner's answer to a
        pending request, then for the command answering the state while the controller owes one, then,
        after a final hold, for its motion's end. Returns how it went (:class:`Lockstep`)."""
        book, gate, rule = self.book, self.gate, self.rule
        give_up = waits.now() + 2.0 * self.response_timeout
        while waits.running and book.has_pending() and waits.now() < give_up:
            waits.for_book(0.01)
            waits.take()
        if not rule.owed(stamp_ns):
            return Lockstep.NOT_OWED
        outcome = Lockstep.ANSWERED
        deadline = waits.now() + self.lockstep_timeout
        while waits.running and gate.last_stamp_ns < stamp_ns and rule.commanded():
            remaining = deadline - waits.now()
            if remaining <= 0.0:
                self.lifecycle.give_up_final_hold()
                outcome = Lockstep.TIMED_OUT
                break
            waits.for_command(min(remaining, 0.01))
            waits.take()
        self._wait_for_end(waits)
        return outcome

    def _wait_for_end(self, waits):
        """After the controller's final hold, wait for the motion's end before stepping on.

        The end is booked by another thread (the final status); waiting for it here makes the
        simulation go idle (and, with ``fast_idle_rtf:=0``, pause) at the step after that hold,
        fixed by sim time alone, not at whatever step the status happens to be handled.
        """
        ended = self.lifecycle.take_applied_final_hold()
        give_up = waits.now() + 2.0 * self.response_timeout
        while ended and waits.running and self.book.active_id() == ended and waits.now() < give_up:
            waits.for_book(0.01)
