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
    """

    def __init__(self, span_ns, tolerance, max_velocity, driver_gap_ns):
        self.span_ns = int(span_ns)
        self.tolerance = float(tolerance)
        self.max_velocity = np.asarray(max_velocity, dtype=float)
        self.driver_gap_ns = int(driver_gap_ns)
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

    def mismatch(self, stamp_ns, position):
        """Why a request stamped ``stamp_ns`` starting at ``position`` cannot be the driver's; "" when it
        can; None when it cannot be told yet (no state at or after its stamp has arrived)."""
        position = np.asarray(position, dtype=float)
        if position.shape != self.max_velocity.shape or not np.all(np.isfinite(position)):
            return f"start_position must be {self.max_velocity.size} finite values"
        if not self._states or stamp_ns > self._states[-1][0]:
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
