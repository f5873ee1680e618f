"""The driver's ``/diagnostics`` status: servo-loop rate, CPU, overruns, watchdog, refusals, read server."""

import time

from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus, KeyValue

from ..hardware.servo_kernel import kernel_name


class LoopDiagnostics:
    """Builds one DiagnosticArray per call from the counters, with rates over the time since the last call.

    Parameters
    ----------
    name : str
        Status name (the node's full name and what it reports on).
    mode : str
        Driver mode, the status message.
    """

    def __init__(self, name, mode):
        self.name = name
        self.mode = mode
        self._last = (time.monotonic(), 0, 0.0)

    def report(self, core, loop, supervisor, stamp, drops=None):
        """The status now.

        Parameters
        ----------
        core : dexter_driver.hardware.core.DriverCore
            Steps, rate and statistics.
        loop : dexter_driver.servo.servo_loop.ServoLoop
            Loop CPU time and pacer counters.
        supervisor : dexter_driver.reads.read_supervisor.ReadServerSupervisor or None
            The read-server process (None: served by the node).
        stamp : builtin_interfaces.msg.Time
            Header stamp.
        drops : dexter_common.drops.DropCounter, optional
            Received messages dropped, by topic and reason.
        """
        now, steps, cpu = time.monotonic(), core.steps, loop.cpu_s
        last_wall, last_steps, last_cpu = self._last
        self._last = (now, steps, cpu)
        elapsed = max(now - last_wall, 1e-9)
        window = max(steps - last_steps, 1)
        stats, pacer = core.statistics(), loop.pacer
        restarts = supervisor.restarts if supervisor is not None else 0
        status = DiagnosticStatus(level=DiagnosticStatus.OK, name=self.name, message=f"{self.mode} mode",
                                  hardware_id="dexter-sim")
        dropped = drops.count() if drops is not None else 0
        if stats.watchdog_trips or pacer.overruns or restarts or dropped:
            status.level = DiagnosticStatus.WARN
        values = {
            "sim_time_s": f"{core.time:.3f}",
            "control_rate_hz": f"{core.rate:.1f}",
            "achieved_steps_per_wall_second": f"{(steps - last_steps) / elapsed:.1f}",
            "real_time_factor": f"{(steps - last_steps) * core.period / elapsed:.3f}",
            "loop_cpu_us_per_step": f"{1e6 * (cpu - last_cpu) / window:.1f}",
            "servo_kernel": kernel_name(),
            "overruns": str(pacer.overruns),
            "lockstep_timeouts": str(loop.lockstep_timeouts),
            "skipped_periods": str(pacer.skipped),
            "watchdog_trips": str(stats.watchdog_trips),
            "refused_commands": str(stats.refused_commands),
            "newest_command_stamp_ns": str(loop.gate.last_stamp_ns),
            "last_refusal": stats.last_refusal,
            "read_server": f"process {supervisor.pid}" if supervisor is not None else "node",
            "read_server_restarts": str(restarts),
            "optional_streams": ", ".join(loop.optional_streams()) or "none (nobody subscribes)",
        }
        if drops is not None:
            values.update(drops.values())
        status.values = [KeyValue(key=k, value=v) for k, v in values.items()]
        report = DiagnosticArray(status=[status])
        report.header.stamp = stamp
        return report
