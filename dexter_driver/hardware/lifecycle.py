"""How the driver's motions end: the one record the servo core, the motion book, the command gate and the
lockstep rule consult.

A motion ends in one of three ways, and each decides what of it the arm may still take:

- *as planned*: the book closes it SUCCEEDED or ABORTED (the controller's final status, or the
  driver's own abort when no answer came or its commands were lost). No more commands are due for it:
  the servo core neither brakes nor trips its watchdog for it. The controller ends such a motion with
  a hold at where it leaves the arm, its *final hold*, owed once if a controller had accepted it;
- *by the driver*: its stop or hold ended it (``stop``, a cancel, no answer in time). Its commands
  still on their way are refused: the driver's stop owns the arm from then on;
- *commands lost*: its watchdog tripped (the controller went silent; the core brakes to a stop). Its
  commands are refused: one that comes later is stale (a controller frozen and resumed), and no final
  hold is owed for it, however the book later closes the motion.

The servo core's hand-over of a command and the check that its motion may still command the arm are
one step: the core takes :attr:`MotionLifecycle.lock` for both, and calls the ``*_locked`` methods with
it held. Every other method takes the lock itself. No ROS in here.
"""

import threading
from dataclasses import dataclass
from enum import Enum

from dexter_model.motion_state import MotionState

#: The states in which the controller ended the motion (or would have): a final hold follows.
PLANNED_ENDS = frozenset({MotionState.SUCCEEDED, MotionState.ABORTED})


class RefusalKind(Enum):
    """Why the servo core refused a command or a hold."""

    #: Not finite, the wrong sizes, or outside the joint or effort limits.
    INVALID = "invalid"
    #: Of a motion whose watchdog tripped: stale.
    TRIPPED = "tripped"
    #: Of a motion the driver ended (a stop, or a hold of its own).
    ENDED = "ended"


@dataclass(frozen=True)
class Refusal:
    """A refused command or hold: the kind and the text for diagnostics."""

    kind: RefusalKind
    text: str

    @property
    def old_motion(self):
        """True when the request itself was fine but its motion is over (tripped or ended)."""
        return self.kind is not RefusalKind.INVALID

    def __str__(self):
        return self.text


@dataclass(frozen=True)
class ClosedMotion:
    """The motion the book closed last: its id (0: none yet), its final state and whether a controller had
    accepted it before it ended."""

    motion_id: int = 0
    state: MotionState = None
    accepted: bool = False


class MotionLifecycle:
    """The record of how the motions ended (see the module); thread-safe."""

    def __init__(self):
        #: Guards every field; the servo core's hand-over lock too.
        self.lock = threading.Lock()
        self._closed = ClosedMotion()
        self._tripped = 0
        self._ended_by_driver = 0
        self._ended_as_planned = 0
        #: How many motions ended as planned so far: the servo loop peeks at it, without the lock, every step
        #: (a new end is then at worst seen one step later) and asks :meth:`ended_as_planned` when it changed.
        self.planned_ends = 0
        #: The motion whose final hold was applied or given up on last.
        self._final_hold = 0
        #: The motion whose final hold was applied since the servo loop last looked (0: none).
        self._unseen_final_hold = 0

    # --- the servo core, its lock held ------------------------------------------------

    def refusal_locked(self, kind, motion_id):
        """Why a ``kind`` ("command", "hold") of ``motion_id`` may not command the arm any more, or None."""
        if not motion_id:
            return None
        if motion_id == self._tripped:
            return Refusal(RefusalKind.TRIPPED, f"{kind} of motion {motion_id} after its watchdog tripped (stale)")
        if motion_id == self._ended_by_driver:
            return Refusal(RefusalKind.ENDED, f"{kind} of motion {motion_id} after the motion was ended")
        return None

    def end_locked(self, motion_id):
        """The driver's stop or hold ends ``motion_id`` (0: none): its later commands are refused."""
        if motion_id:
            self._ended_by_driver = int(motion_id)

    def trip_locked(self, motion_id):
        """The watchdog tripped on ``motion_id``: its commands are lost, its later ones stale."""
        self._tripped = int(motion_id)

    # --- any thread --------------------------------------------------------------------

    def closed(self, motion_id, state, accepted):
        """The book closed ``motion_id`` in ``state`` (``accepted``: a controller had accepted it)."""
        with self.lock:
            self._closed = ClosedMotion(int(motion_id), state, bool(accepted))
            if state in PLANNED_ENDS:
                self._ended_as_planned = int(motion_id)
                self.planned_ends += 1

    def last_closed(self):
        """The :class:`ClosedMotion` the book closed last."""
        with self.lock:
            return self._closed

    def ended_as_planned(self, motion_id):
        """True when ``motion_id`` (not 0) ended as planned: no more commands are due for it."""
        with self.lock:
            return motion_id != 0 and motion_id == self._ended_as_planned

    def commands_lost(self, motion_id):
        """True when the watchdog tripped on ``motion_id`` (not 0). A trip of another motion says nothing
        about this one."""
        with self.lock:
            return motion_id != 0 and motion_id == self._tripped

    def final_hold_due(self, motion_id):
        """True when ``motion_id`` has its final hold still to come: the motion closed last, accepted by a
        controller, ended as planned, neither tripped nor ended by the driver, its hold not yet applied nor
        given up on. A motion that ended unanswered was never commanded: no hold is due for it."""
        with self.lock:
            return self._final_hold_due_locked(motion_id)

    def final_hold_owed(self):
        """True while the motion closed last has its final hold still to come (:meth:`final_hold_due`)."""
        with self.lock:
            return self._final_hold_due_locked(self._closed.motion_id)

    def _final_hold_due_locked(self, motion_id):
        closed = self._closed
        return (motion_id != 0 and motion_id == closed.motion_id and closed.accepted and closed.state in PLANNED_ENDS
                and self.refusal_locked("hold", motion_id) is None and motion_id != self._final_hold)

    def final_hold_applied(self, motion_id):
        """A hold of ``motion_id`` (not 0) reached the core: its final hold, before or after its end."""
        with self.lock:
            self._final_hold = self._unseen_final_hold = int(motion_id)

    def give_up_final_hold(self):
        """The final hold of the motion closed last did not come in time: it is not waited for again."""
        with self.lock:
            self._final_hold = self._closed.motion_id

    def forget_final_hold(self):
        """A reset: no final hold is waited for or applied any more (it was of the state before the reset)."""
        with self.lock:
            self._final_hold = self._closed.motion_id
            self._unseen_final_hold = 0

    def take_applied_final_hold(self):
        """The motion whose final hold was applied since the last call (0: none); the servo loop waits
        for that motion's end before it steps on."""
        with self.lock:
            motion_id, self._unseen_final_hold = self._unseen_final_hold, 0
            return motion_id
