"""What the controller believes of the messages it receives (no ROS).

Anyone on the DDS domain can publish ``motion_request`` and
``planned_trajectory``. The controller tracks a trajectory only for a motion
whose request it has seen and found consistent with the arm: the driver puts
the measured joint positions in every request, so a genuine request starts
where one of the recent ``joint_states`` was. A foreign request made up
without looking at the arm fails that test; one that copies a genuine state
cannot be told from the driver's own without DDS security (see README).

The controller also watches the stamps of ``joint_states``: a stamp that goes
back (a restarted driver in fast mode, whose time starts at 0) or a gap of
more than ``driver_gap`` (a driver that was gone) means that the motion it
tracks belongs to a driver that no longer exists: it is abandoned, and no
command of it is sent to the new driver.
"""

from collections import deque

import numpy as np

#: A request may be stamped this much before the oldest state kept (a state the controller missed), ns.
EDGE_NS = 50_000_000


class StateHistory:
    """The recent measured joint positions, by stamp.

    Parameters
    ----------
    span_ns : int
        How far back the history reaches, ns of the stamps.
    tolerance : float
        Position tolerance of the consistency check, rad.
    max_velocity : numpy.ndarray
        Joint speed limits, rad/s: a request stamped between two states may lie that far off them.
    driver_gap_ns : int
        Largest forward gap between two states of one driver, ns.
    lead_ns : int
        How far after the newest state a request may be stamped and still be checked against it at once, ns:
        less than one state period. The driver stamps a request with its newest reading, which is a control
        step after the state it published last when the simulation was paused (or stepped) between two
        states: the next state may then not come until the simulation plays again, and a request waiting for
        it would never be answered.
    """

    def __init__(self, span_ns, tolerance, max_velocity, driver_gap_ns, lead_ns=0):
        self.span_ns = int(span_ns)
        self.tolerance = float(tolerance)
        self.max_velocity = np.asarray(max_velocity, dtype=float)
        self.driver_gap_ns = int(driver_gap_ns)
        self.lead_ns = int(lead_ns)
        self._states = deque()

    def add(self, stamp_ns, position):
        """Record one state; returns True when it starts a new driver's time line (history cleared)."""
        restarted = bool(self._states) and not 0 <= stamp_ns - self._states[-1][0] <= self.driver_gap_ns
        if restarted:
            self._states.clear()
        self._states.append((int(stamp_ns), np.asarray(position, dtype=float)))
        while self._states[0][0] < stamp_ns - self.span_ns:
            self._states.popleft()
        return restarted

    def clear(self):
        """Forget every state (they belong to a driver that is gone)."""
        self._states.clear()

    def mismatch(self, stamp_ns, position):
        """Why a request stamped ``stamp_ns`` starting at ``position`` cannot be the driver's; "" when it
        can; None when it cannot be told yet (no state at or after its stamp, or within ``lead_ns`` before it,
        has arrived)."""
        position = np.asarray(position, dtype=float)
        if position.shape != self.max_velocity.shape or not np.all(np.isfinite(position)):
            return f"start_position must be {self.max_velocity.size} finite values"
        if not self._states or stamp_ns > self._states[-1][0] + self.lead_ns:
            if self._states and stamp_ns > self._states[-1][0] + self.driver_gap_ns:
                return "stamped after the recent joint_states"
            return None
        stamps = np.array([s for s, _ in self._states])
        if stamp_ns < stamps[0] - EDGE_NS:
            return "stamped before the recent joint_states"
        k = int(np.argmin(np.abs(stamps - stamp_ns)))
        allowed = self.tolerance + self.max_velocity * abs(stamp_ns - stamps[k]) * 1e-9
        off = np.abs(position - self._states[k][1])
        if np.any(off > allowed):
            j = int(np.argmax(off - allowed))
            return f"start_position J{j} is {np.degrees(off[j]):.3f} deg from the measured joint state"
        return ""


class PublisherWatch:
    """Tells a new publisher of ``joint_states`` (a restarted driver) from the one before it.

    The stamps cannot always tell: a restarted driver in fast mode counts its time from 0, but when
    discovery is slow its first state to arrive may already be stamped just after the old driver's
    last one. The number of matched publishers can: a state that arrives while one more publisher is
    matched than at the previous state, or after the count fell (the old driver's writer gone), comes
    from a writer that was not there before.

    A state that arrives proves a matched writer, whatever the count says: the middleware can hand a
    reader its first sample before its matched count has caught up (the match is recorded, then
    announced). A count of 0 at a state is read as 1; taken as it is, it would make the next state of
    the same driver, at a count of 1, look like a new one (a freshly started controller would abandon
    the first motion of a driver that never went away).
    """

    def __init__(self):
        self._known = None

    def state(self, count):
        """A state arrived while ``count`` publishers are matched; True when one of them is new."""
        count = max(int(count), 1)
        new = self._known is not None and count > self._known
        self._known = count
        return new

    def lost(self, count):
        """A publisher went away: ``count`` are matched now."""
        if self._known is not None:
            self._known = min(self._known, int(count))
