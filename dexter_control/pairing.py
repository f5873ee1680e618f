"""Which planned trajectory the controller starts, and at which state (no ROS).

A trajectory is tracked only for a motion whose request the controller has
seen and found consistent with the arm (:mod:`dexter_control.plausibility`).
The request and its trajectory come from different writers (driver and
planner) and may arrive in either order; a request made after the newest
joint state received cannot be checked until a state at or after its stamp
arrives. :class:`MotionPairing` keeps what is waiting for its partner, a few
motions deep, and says what to start:

- a trajectory starts once its motion's request has passed the check; one
  that comes first waits for it;
- a trajectory of the motion started last is the same motion planned again
  (the driver re-sends a request the planner has not answered yet): ignored;
- a motion starts at the first state sampled after its request (the request
  carries a state the controller may or may not have received before the
  trajectory; starting there or at the next one would depend on the order of
  arrival). In fast mode the driver waits at that state for its command, so
  a trajectory that arrives after it has the controller answer it then;
- joint_states from a new driver (see :class:`~dexter_control.plausibility.StateHistory`)
  abandon everything kept: it belongs to a driver that is gone.

What is given up on comes back as :class:`Dropped` values, for the node's
drop counts.
"""

from collections import OrderedDict, deque
from dataclasses import dataclass, field
from enum import Enum

from dexter_common.drops import DropReason

#: Requested motions, early trajectories and unchecked requests remembered (each).
KEPT_MOTIONS = 8


class Received(Enum):
    """The kind of message a drop is of."""

    REQUEST = "motion request"
    TRAJECTORY = "planned trajectory"


@dataclass(frozen=True)
class Dropped:
    """A request or a trajectory the pairing gave up on."""

    received: Received
    reason: DropReason
    motion_id: int
    detail: str = ""


@dataclass
class Pairing:
    """What one received message changed.

    Attributes
    ----------
    started : list
        The trajectories to start now, in this order (each as it was given to
        :meth:`MotionPairing.trajectory`); a later one preempts the one before it.
    dropped : list of Dropped
        What was given up on.
    abandoned : bool
        The joint states come from a new driver: the motion tracked must be forgotten.
    """

    started: list = field(default_factory=list)
    dropped: list = field(default_factory=list)
    abandoned: bool = False


class MotionPairing:
    """Pairs motion requests with planned trajectories, and says at which state a motion starts.

    Parameters
    ----------
    history : dexter_control.plausibility.StateHistory
        The recent joint states the requests are checked against (owned by this pairing from now on).
    kept : int
        Motions remembered of each kind (requests seen, early trajectories, unchecked requests).
    """

    def __init__(self, history, kept=KEPT_MOTIONS):
        self.history = history
        self.kept = int(kept)
        self._requested = deque(maxlen=self.kept)
        self._early = OrderedDict()
        self._unchecked = OrderedDict()
        self._last_started = 0
        #: The running motion is tracked from the state stamped this (ns) on.
        self._start_ns = 0

    def request(self, motion_id, stamp_ns, start_position):
        """A motion request (not a stop) stamped ``stamp_ns`` (ns) made at ``start_position`` (rad)."""
        result = Pairing()
        self._check(motion_id, stamp_ns, start_position, result)
        return result

    def trajectory(self, motion_id, stamp_ns, trajectory):
        """A successful planned trajectory of ``motion_id``, stamped with its request (ns); ``trajectory`` is
        handed back in :attr:`Pairing.started` when it is to start."""
        result = Pairing()
        if motion_id == self._last_started:
            return result
        if motion_id in self._requested:
            self._start(motion_id, stamp_ns, trajectory, result)
            return result
        self._early[motion_id] = (stamp_ns, trajectory)
        self._trim(self._early, Received.TRAJECTORY, DropReason.UNREQUESTED_MOTION, result)
        return result

    def state(self, stamp_ns, position, new_driver=False):
        """A joint state stamped ``stamp_ns`` (ns) at ``position`` (rad); ``new_driver``: its publisher is new.

        The requests it makes checkable are checked (and their waiting trajectories started).
        """
        result = Pairing()
        if new_driver:
            self.history.clear()
        if self.history.add(stamp_ns, position) or new_driver:
            self._abandon()
            result.abandoned = True
        for motion_id in [k for k, (stamp, _) in self._unchecked.items() if stamp <= stamp_ns]:
            self._check(motion_id, *self._unchecked.pop(motion_id), result)
        return result

    def tracks(self, stamp_ns):
        """True when the motion started last is tracked at the state stamped ``stamp_ns`` (ns): it starts at
        the first state after its request."""
        return stamp_ns >= self._start_ns

    def _check(self, motion_id, stamp_ns, start_position, result):
        mismatch = self.history.mismatch(stamp_ns, start_position)
        if mismatch is None:  # made after the newest state received: checked when a state at its stamp comes
            self._unchecked[motion_id] = (stamp_ns, start_position)
            self._trim(self._unchecked, Received.REQUEST, DropReason.FUTURE_STAMP, result)
        elif mismatch:
            result.dropped.append(Dropped(Received.REQUEST, DropReason.START_MISMATCH, motion_id, mismatch))
        else:
            if motion_id not in self._requested:
                self._requested.append(motion_id)
            early = self._early.pop(motion_id, None)
            if early is not None:
                self._start(motion_id, *early, result)

    def _start(self, motion_id, stamp_ns, trajectory, result):
        self._last_started = motion_id
        self._start_ns = stamp_ns + 1
        result.started.append(trajectory)

    def _trim(self, kept, received, reason, result):
        while len(kept) > self.kept:
            motion_id, _ = kept.popitem(last=False)
            result.dropped.append(Dropped(received, reason, motion_id))

    def _abandon(self):
        self._requested.clear()
        self._early.clear()
        self._unchecked.clear()
        self._last_started = 0
        self._start_ns = 0
