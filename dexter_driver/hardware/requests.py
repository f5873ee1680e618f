"""What the servo core can be asked to do next, handed from any thread to the servo loop.

One request waits in the core's :class:`RequestSlot`; a newer one replaces it
(the latest word counts), and the servo loop takes it at the start of a step.
:class:`LoopStatistics` counts what came of them.
"""

import dataclasses
from dataclasses import dataclass

from .reference import Horizon


@dataclass(frozen=True)
class Track:
    """Follow a validated command horizon."""

    horizon: Horizon


@dataclass(frozen=True)
class Stop:
    """Controlled stop: every joint decelerates at its acceleration limit, then holds."""


@dataclass(frozen=True)
class Hold:
    """Hold ``position`` (rad, validated), or the measured position when it is None."""

    position: tuple = None


@dataclass
class LoopStatistics:
    """Diagnostics of the servo loop: watchdog trips and refused commands (with the last reason)."""

    watchdog_trips: int = 0
    refused_commands: int = 0
    last_refusal: str = ""


#: Any of the requests above.
Request = Track | Stop | Hold


class RequestSlot:
    """The core's pending request, and the check that its motion may still command the arm, in one step.

    A request of a motion the lifecycle refuses (its watchdog tripped, or the driver ended it) is
    counted and refused under the lock that hands requests over: a stop of that motion comes either
    before it (and refuses it) or after it (and replaces it).

    Parameters
    ----------
    lifecycle : dexter_driver.hardware.lifecycle.MotionLifecycle
        How the motions ended; its lock is the slot's.
    """

    def __init__(self, lifecycle):
        self.lifecycle = lifecycle
        self.lock = lifecycle.lock
        self.stats = LoopStatistics()
        #: The request waiting for the servo loop (None: none). The loop peeks at it without the lock:
        #: a new request is at worst seen one step later.
        self.pending = None

    def put(self, request, motion_id=0, ends=0):
        """Hand ``request`` of ``motion_id`` over, ending motion ``ends`` (0: none, see
        :meth:`~.lifecycle.MotionLifecycle.end_locked`); returns None, or the :class:`~.lifecycle.Refusal`."""
        kind = "hold" if isinstance(request, Hold) else "command"
        with self.lock:
            refusal = self.lifecycle.refusal_locked(kind, motion_id)
            if refusal is not None:
                return self._count(refusal)
            self.pending = request
            self.lifecycle.end_locked(ends)
        return None

    def refuse(self, refusal):
        """Count a request refused before it reached the slot (an invalid horizon); returns ``refusal``."""
        with self.lock:
            return self._count(refusal)

    def _count(self, refusal):
        self.stats.refused_commands += 1
        self.stats.last_refusal = refusal.text
        return refusal

    def take(self):
        """The waiting request, or None; the slot is empty after it (loop thread)."""
        with self.lock:
            request, self.pending = self.pending, None
            return request

    def trip(self, motion_id):
        """The watchdog tripped on ``motion_id``: count it, and book it in the lifecycle (loop thread)."""
        with self.lock:
            self.stats.watchdog_trips += 1
            self.lifecycle.trip_locked(motion_id)

    def statistics(self):
        """A copy of :attr:`stats` (a consistent snapshot, safe from any thread)."""
        with self.lock:
            return dataclasses.replace(self.stats)
