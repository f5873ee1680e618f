"""Losing the controller in the middle of a move, as the fault tests and the fault benchmark do it.

One scenario: a fresh suite, a long joint move at full speed, and once it cruises the controller is
killed (SIGKILL) or frozen (SIGSTOP, then resumed with SIGCONT). The figures come from the driver's
``joint_states`` (end-effector positions by forward kinematics of the encoder readings), the driver's
newest applied command (its stamp, in ``/diagnostics``: the kill point) and the reference there, from
the controller's ``joint_command`` messages.
"""

import os
import signal
import time
from dataclasses import dataclass

import numpy as np

from dexter_model import RobotModel
from dexter_model.kernel import FusedKernel

from .client import RosClient, drop_counts, newest_diagnostic_values, stamp_ns, wait_until
from .suite import NAMESPACE, Suite, move_arm_q

MODEL = RobotModel.from_yaml("dexter")
#: A move that cruises at full speed on every joint for about a second (deg from home).
FAR_OFFSET_DEG = np.array([60.0, -30.0, 40.0, 50.0, -40.0, 60.0, -50.0, 60.0])


@dataclass
class StopFigures:
    """What happened after the controller was lost (lengths in mm, times in s of sim time)."""

    how: str
    mode: str
    ee_speed_mm_s: float
    travel_mm: float
    allowed_mm: float
    ramp_distance_mm: float
    lag_mm: float
    rebound_mm: float
    hold_drift_mm: float
    hold_window_s: float
    answer: str
    success: bool
    dropped_commands: int
    watchdog_trips: int
    stale_commands: int = 0

    @property
    def passed(self):
        """The targets: travel <= lag + ramp + 1 mm, rebound <= 0.1 mm, drift <= 0.01 mm, the move failed,
        every command sent after SIGCONT dropped."""
        return (self.travel_mm <= self.allowed_mm and self.rebound_mm <= 0.1 and self.hold_drift_mm <= 0.01
                and not self.success and self.dropped_commands >= self.stale_commands)


def _tips(positions):
    kernel = FusedKernel(MODEL)
    return np.array([kernel.fk(list(q))[:3, 3] for q in positions]) * 1000.0


def path_length_mm(tips, dead_band_mm=0.01):
    """Length of a path of end-effector positions (mm), counting a step only once the tip has moved
    ``dead_band_mm`` from the last point counted: the encoders' one-count dither at rest is no travel."""
    length, last = 0.0, tips[0]
    for tip in tips[1:]:
        step = float(np.linalg.norm(tip - last))
        if step >= dead_band_mm:
            length += step
            last = tip
    return length


def ramp_distance_mm(q, qd, brake_after_s, transmission="rigid"):
    """End-effector path length (mm) of the driver's controlled stop from state ``(q, qd)``: the reference
    runs on at ``qd`` for ``brake_after_s``, then brakes, all joints synchronised at their limits (the
    deceleration fading out at the end as the ``transmission``'s stops do)."""
    from dexter_driver.hardware.reference import stop_ramp
    from dexter_driver.hardware.transmission import stop_taper_s

    start = np.asarray(q) + np.asarray(qd) * brake_after_s
    ramp = stop_ramp(0.0, start, np.asarray(qd), np.zeros(MODEL.n), MODEL.limits.acceleration, MODEL.limits.lower,
                     MODEL.limits.upper, 0.004, taper=stop_taper_s(MODEL.config, transmission))
    dense = [ramp.sample(t)[0] for t in np.linspace(0.0, ramp.end_time, 400)]
    path = _tips([q] + dense)
    return float(np.linalg.norm(np.diff(path, axis=0), axis=1).sum())


def reference_at(command, stamp):
    """The reference ``(q, qd)`` (rad, rad/s) of a ``joint_command`` at sim time ``stamp`` (ns), within
    its horizon: the driver's newest applied command may be one this observer missed (a controller killed
    while sending reaches the driver and not always the observer), and the one before it carries its
    reference too."""
    n = MODEL.n
    times = stamp_ns(command) * 1e-9 + np.asarray(command.sample_times)
    t = stamp * 1e-9
    if not times[0] <= t <= times[-1]:
        raise ValueError(f"{t:.4f} s lies outside the command's horizon [{times[0]:.4f}, {times[-1]:.4f}] s")
    position = np.asarray(command.position).reshape(-1, n)
    velocity = np.asarray(command.velocity).reshape(-1, n)
    return (np.array([np.interp(t, times, position[:, j]) for j in range(n)]),
            np.array([np.interp(t, times, velocity[:, j]) for j in range(n)]))


def _seen(statuses, states, move):
    """What this observer had received, for a scenario that did not go as planned."""
    tail = [(s.motion_id, s.state, round(s.progress, 3)) for s in statuses[-5:]]
    answer = repr(move.result().message) if move.done() else "none yet"
    newest = f"{stamp_ns(states[-1]) * 1e-9:.3f} s" if states else "none"
    return (f"{len(statuses)} motion_status received, the last (motion id, state, progress): {tail}; "
            f"{len(states)} joint_states, the newest at {newest}; the move's answer: {answer}")


def lose_controller(how="kill", mode="fast", hold_s=10.0, transmission="rigid"):
    """Run the scenario once; returns its :class:`StopFigures`.

    Parameters
    ----------
    how : str
        ``kill`` (SIGKILL) or ``freeze`` (SIGSTOP; SIGCONT once the arm holds, to check that the stale
        commands it then sends are not applied).
    mode : str
        Driver mode, ``fast`` or ``realtime``.
    hold_s : float
        Sim seconds of hold measured after the stop.
    transmission : str
        The driver's ``transmission``: ``rigid`` (the stop's own behaviour) or ``cable`` (the encoders
        also see the elastic transmission ring after the stop).
    """
    from diagnostic_msgs.msg import DiagnosticArray
    from sensor_msgs.msg import JointState

    from dexter_interfaces.msg import JointCommand, MotionStatus
    from dexter_interfaces.srv import MoveArmQ

    from dexter_driver.settings import DriverSettings

    settings = DriverSettings.from_config(MODEL.config, mode=mode)
    suite = Suite(driver_params={"mode": mode, "fast_idle_rtf": 2.0, "transmission": transmission})
    client = RosClient(f"faults_{how}_{mode}")
    try:
        suite.wait_ready(client)
        states = client.collect(JointState, f"{NAMESPACE}/joint_states", depth=100000, matched=True)
        commands = client.collect(JointCommand, f"{NAMESPACE}/joint_command", depth=100000, matched=True)
        # Matched before the timed move: it is watched from its start.
        statuses = client.collect(MotionStatus, f"{NAMESPACE}/motion_status", matched=True)
        diagnostics = client.collect(DiagnosticArray, "/diagnostics")
        home = MODEL.to_user(MODEL.home)
        goal = np.clip(home + FAR_OFFSET_DEG, np.degrees(MODEL.limits.lower) + 1, np.degrees(MODEL.limits.upper) - 1)
        # Make sure the driver sees planner and controller before the timed move.
        assert move_arm_q(client, home, velocity=1.0).success
        move = client.service(MoveArmQ, f"{NAMESPACE}/move_arm_q").call_async(
            MoveArmQ.Request(q=goal.tolist(), velocity=1.0, wait=True))
        try:
            wait_until(lambda: move.done() or any(s.state == MotionStatus.EXECUTING and 0.3 < s.progress < 0.6
                                                  for s in statuses), 120, what="the move cruising")
        except TimeoutError as error:
            raise TimeoutError(f"{error}; {_seen(statuses, states, move)}\n{suite.output()[-4000:]}") from None
        if move.done():
            raise RuntimeError(f"the move answered before it was seen cruising; {_seen(statuses, states, move)}")
        controller = suite.nodes["controller"]
        os.kill(controller.pid, signal.SIGKILL if how == "kill" else signal.SIGSTOP)
        time.sleep(0.5)
        wait_until(move.done, 120, what="the move's answer")
        answer = move.result()
        time.sleep(1.5)  # one more diagnostics period of the driver: its newest applied command
        values = newest_diagnostic_values(diagnostics) or {}
        kill_ns = int(values["newest_command_stamp_ns"])
        last = max((c for c in commands if c.mode == JointCommand.MODE_TRACK and stamp_ns(c) <= kill_ns),
                   key=stamp_ns)
        wait_until(lambda: states and stamp_ns(states[-1]) > kill_ns + int((hold_s + 3.0) * 1e9), 600,
                   what="the hold after the stop")
        if how == "freeze":
            sent_before = len(commands)
            os.kill(controller.pid, signal.SIGCONT)
            resumed_at = stamp_ns(states[-1])
            wait_until(lambda: stamp_ns(states[-1]) > resumed_at + int(1.0 * 1e9), 120, what="time after SIGCONT")
        after = [m for m in states if stamp_ns(m) >= kill_ns]
        q_ref, qd_ref = reference_at(last, kill_ns)
        path = _tips([m.position for m in after])
        travel = path_length_mm(path)
        kernel = FusedKernel(MODEL)
        speed = float(np.linalg.norm(kernel.jacobian(list(q_ref))[:3] @ qd_ref)) * 1000.0
        # What the reference covers from the kill: the arm first closes its tracking lag to it.
        lag = float(np.linalg.norm(_tips([q_ref])[0] - path[0]))
        ramp = ramp_distance_mm(q_ref, qd_ref, settings.brake_after, transmission)
        distance = np.linalg.norm(path - path[0], axis=1)
        rebound = float(np.max(np.maximum.accumulate(distance) - distance))
        stamps = np.array([stamp_ns(m) for m in after])
        window = stamps >= stamps[-1] - int(hold_s * 1e9)
        hold = path[window]
        drift = float(np.linalg.norm(hold - hold[0], axis=1).max())
        stale = len(commands) - sent_before if how == "freeze" else 0

        def latest():
            values = newest_diagnostic_values(diagnostics) or {}
            return values, sum(drop_counts(values, "joint_command").values())

        # The driver reports once a second of wall time: one more period, then up to 10 s more for a report
        # that has seen the stale commands (on a loaded machine they can reach the driver after this observer).
        time.sleep(1.5)
        deadline = time.monotonic() + 10.0
        while time.monotonic() < deadline and latest()[1] < stale:
            time.sleep(0.2)
        values, dropped = latest()
        return StopFigures(how, f"{mode}, {transmission}", speed, travel, lag + ramp + 1.0, ramp, lag, rebound, drift,
                           float(stamps[window][-1] - stamps[window][0]) * 1e-9, answer.message, answer.success,
                           dropped, int(values.get("watchdog_trips", 0)), stale)
    finally:
        if how == "freeze" and suite.nodes["controller"].alive():
            os.kill(suite.nodes["controller"].pid, signal.SIGCONT)
        client.close()
        suite.stop()
