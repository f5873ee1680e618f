"""The state one action goal shares between its execution and its cancel callback (no ROS).

Both action servers of the driver (``move_arm``, ``follow_joint_trajectory``) keep one
:class:`GoalRun` per goal, by goal id, from the start of its execution to its end: goals that
come and go meanwhile (refused busy, preempting) never touch another goal's run.
"""

import threading


class GoalRun:
    """One goal's motion id and cancel.

    A cancel may come before the motion has an id or after: :meth:`cancel` and :meth:`opened` take
    the same lock, so exactly one of them sees the other and the goal's motion is stopped exactly once
    (by the cancel callback once it has an id, else by the opener before the motion is requested).
    """

    def __init__(self):
        self._lock = threading.Lock()
        self._motion_id = None
        self._cancel_requested = False
        #: The newest motion_status of the goal's motion that the driver accepted (None before one).
        self.last_status = None

    @property
    def cancel_requested(self):
        """True once a cancel of the goal was accepted."""
        with self._lock:
            return self._cancel_requested

    def opened(self, motion_id):
        """The goal's motion got its id; returns True when a cancel came first (stop it before it is requested)."""
        with self._lock:
            self._motion_id = int(motion_id)
            return self._cancel_requested

    def cancel(self):
        """Note a cancel; returns the id of the goal's motion to stop, or None before it has one."""
        with self._lock:
            self._cancel_requested = True
            return self._motion_id


def cancel_run(runs, goal_id, stop, message):
    """The cancel of goal ``goal_id`` (a key of ``runs``, goal id -> :class:`GoalRun`): stops exactly that goal's
    motion, with ``stop(message, motion_id=...)``, once it has an id; before, the opener stops it (see
    :meth:`GoalRun.opened`). A goal with no run (not executing yet, or ended) has nothing to stop."""
    run = runs.get(goal_id)
    motion_id = run.cancel() if run is not None else None
    if motion_id is not None:
        stop(message, motion_id=motion_id)
