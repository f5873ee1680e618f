"""Pacing of the servo loop against the wall clock.

``realtime``: step k is due at ``start + k * period``. A late step runs at
once (catching up); after a stall longer than ``max_catch_up_steps``
periods the schedule is moved forward instead, so a stall never turns into a
burst of hundreds of back-to-back steps. Simulated time still advances
exactly one period per step.

Wake-ups come once every ``steps_per_wakeup`` steps: the first step of a
group waits for its due time, the others of the group run straight after it
(at most ``steps_per_wakeup - 1`` periods early). A sleep and its wake-up
cost more CPU than a physics step on a virtual machine (about 40 us here,
and the caches go cold), so the driver wakes once per state publication.

``fast``: steps run back to back while a motion is pending or running (the
driver then waits on the controller in lockstep instead); while idle, the
real-time factor is capped at ``idle_rtf`` (0 pauses the simulation until a
motion arrives, a negative value removes the cap).
"""

import time


class Pacer:
    """Decides when the next step may run, and counts overruns.

    Parameters
    ----------
    period : float
        Control period, s.
    fast : bool
        Fast mode (else realtime).
    idle_rtf : float
        Fast mode: maximum real-time factor while idle; 0 pauses, < 0 is unlimited.
    max_catch_up_steps : int
        Realtime mode: largest backlog (in periods) that is caught up.
    steps_per_wakeup : int
        Steps run per wake-up (>= 1).
    clock : callable
        Monotonic wall clock, s (replaceable in tests).
    sleep : callable
        Sleep function, s.
    """

    def __init__(self, period, fast, idle_rtf, max_catch_up_steps, steps_per_wakeup=1, clock=time.monotonic,
                 sleep=time.sleep):
        if int(steps_per_wakeup) < 1:
            raise ValueError(f"steps_per_wakeup must be >= 1, got {steps_per_wakeup}")
        self.period = float(period)
        self.group = int(steps_per_wakeup)
        self.fast = bool(fast)
        self.idle_rtf = float(idle_rtf)
        self.max_catch_up = int(max_catch_up_steps)
        self.clock = clock
        self.sleep = sleep
        self.overruns = 0
        self.skipped = 0
        self._anchor_wall = None
        self._anchor_step = 0

    def _reanchor(self, step, now):
        self._anchor_wall = now
        self._anchor_step = step

    def restart(self):
        """The step count starts again (a reset of simulated time): the next step anchors the schedule anew."""
        self._anchor_wall = None

    def pace(self, step, busy=lambda: False, wait=None):
        """Block until step number ``step`` may run.

        Parameters
        ----------
        step : int
            Index of the step about to run.
        busy : callable
            True while a motion is pending or running (fast mode runs unpaced
            then); it must also turn true to end a pause (e.g. at shutdown).
        wait : callable, optional
            ``wait(timeout)`` blocking until something changes (fast-mode pause).
        """
        if self.fast:
            if self.idle_rtf < 0:
                return
            if self.idle_rtf == 0 and wait is not None:
                while not busy():
                    wait(0.05)
            if busy() or self.idle_rtf == 0:
                self._reanchor(step, self.clock())
                return
            rate_period = self.period / self.idle_rtf
        else:
            rate_period = self.period
        if step % self.group and self._anchor_wall is not None:
            return  # inside a group: runs straight after the group's first step
        now = self.clock()
        if self._anchor_wall is None:
            self._reanchor(step, now)
        due = self._anchor_wall + (step - self._anchor_step) * rate_period
        lag = now - due
        if lag < 0:
            if -lag > 0.0005:
                self.sleep(-lag)
            return
        if lag > rate_period:
            self.overruns += 1
        if lag > self.max_catch_up * rate_period:
            self.skipped += int(lag / rate_period)
            self._reanchor(step, now)
