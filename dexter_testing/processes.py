"""Processes started by a test or a benchmark, each in its own session, its output kept in a log file.

Each process is stopped by its own id (SIGINT, then SIGKILL of its own process group), and
whatever still runs when the interpreter exits is stopped then. The logs of processes that
exited cleanly are deleted at exit; the others stay for reading. A :class:`LogWindow` copies
the logs of the processes of one stretch of a run (a test) to a folder of one's choice.
"""

import atexit
import collections
import os
import shutil
import signal
import subprocess
import sys
import tempfile
from pathlib import Path

#: Where the console scripts of the suite are (the interpreter's own bin directory).
BIN = Path(sys.executable).parent
#: Log lines that suggest something went wrong.
PROBLEM_MARKERS = ("Traceback", "Error", "error:", "Exception", "exception")

_running = []
_started = []
#: How many node processes this interpreter started, per console script (the session summary prints them).
NODE_STARTS = collections.Counter()


def _stop_at_exit():
    for child in list(_running):
        child.stop(timeout=5.0)
    for child in _started:
        if child.returncode == 0 and not child.problems():
            Path(child.log.name).unlink(missing_ok=True)


atexit.register(_stop_at_exit)


def rss_bytes(pid):
    """Resident set size (``VmRSS`` of ``/proc/<pid>/status``) of process ``pid``, bytes; NaN if it is gone."""
    try:
        for line in Path(f"/proc/{pid}/status").read_text().splitlines():
            if line.startswith("VmRSS:"):
                return 1024.0 * int(line.split()[1])  # the kernel reports kB
    except (OSError, ValueError, IndexError):
        pass
    return float("nan")


def child_pids(pid):
    """Pids of the direct children of process ``pid`` (every thread's), empty once it is gone."""
    children = []
    for task in Path(f"/proc/{pid}/task").glob("*"):
        try:
            children += [int(c) for c in (task / "children").read_text().split()]
        except OSError:
            pass
    return children


def command_line(pid):
    """Arguments of process ``pid`` (empty once it is gone)."""
    try:
        return Path(f"/proc/{pid}/cmdline").read_bytes().decode(errors="replace").split("\0")
    except OSError:
        return []


class ChildProcess:
    """Any command, started in its own session (so that its group, and only it, can be killed).

    Parameters
    ----------
    args : sequence
        Command and arguments.
    name : str
        Label (log file prefix, reports).
    env : dict, optional
        Environment (default: a copy of ``os.environ``, which :func:`dexter_testing.environment.isolate`
        has set up).
    """

    def __init__(self, args, name, env=None):
        self.name = name
        self.args = [str(a) for a in args]
        self.log = tempfile.NamedTemporaryFile("w+", prefix=f"{name}-", suffix=".log", delete=False)
        self.process = subprocess.Popen(self.args, stdout=self.log, stderr=subprocess.STDOUT,
                                        env=os.environ.copy() if env is None else env, start_new_session=True)
        self.returncode = None
        #: How the process ended: "exited before", "SIGINT", "SIGKILL" (None while running).
        self.stopped_by = None
        _running.append(self)
        _started.append(self)

    @classmethod
    def python(cls, code, name):
        """``python -c code`` with this interpreter."""
        return cls([sys.executable, "-c", code], name)

    @property
    def pid(self):
        return self.process.pid

    def output(self):
        """Everything the process printed so far."""
        self.log.flush()
        return Path(self.log.name).read_text(errors="replace")

    def problems(self):
        """Lines of the log that look like errors or tracebacks."""
        return [line for line in self.output().splitlines() if any(k in line for k in PROBLEM_MARKERS)]

    def alive(self):
        return self.process.poll() is None

    def stop(self, timeout=10.0):
        """SIGINT, then SIGKILL of its process group if it does not exit within ``timeout`` s; the exit code."""
        if self.process.poll() is None:
            self.stopped_by = "SIGINT"
            self.process.send_signal(signal.SIGINT)
            try:
                self.process.wait(timeout)
            except subprocess.TimeoutExpired:
                self.stopped_by = "SIGKILL"
                self._kill_group()
                self.process.wait(timeout)
        elif self.stopped_by is None:
            self.stopped_by = "exited before"
        return self._ended()

    def kill(self):
        """SIGKILL of its process group at once, as a crash would; the exit code."""
        if self.process.poll() is None:
            self.stopped_by = "SIGKILL"
            self._kill_group()
            self.process.wait(10.0)
        return self._ended()

    def cpu_seconds(self):
        """User + system CPU time of the process (all its threads) so far, s; NaN once it is gone."""
        try:
            fields = Path(f"/proc/{self.pid}/stat").read_text().rsplit(")", 1)[1].split()
        except OSError:
            return float("nan")
        return (int(fields[11]) + int(fields[12])) / os.sysconf("SC_CLK_TCK")

    def rss_bytes(self):
        """Resident set size of the process now, bytes; NaN once it is gone."""
        return rss_bytes(self.pid)

    def _kill_group(self):
        try:
            os.killpg(self.process.pid, signal.SIGKILL)
        except ProcessLookupError:
            pass

    def _ended(self):
        if self in _running:
            _running.remove(self)
        self.returncode = self.process.returncode
        return self.returncode


class LogWindow:
    """The processes of one stretch of a run: those running when it opens and those started after.

    The pytest plugin opens one per test, so that a failing test keeps the logs of the nodes it ran with
    (a module's suite started before it as well as the nodes it started and stopped itself).
    """

    def __init__(self):
        self._first = len(_started)
        self._running = list(_running)

    def processes(self):
        """Every process of the window, in start order."""
        return self._running + [p for p in _started[self._first:] if p not in self._running]

    def save(self, folder):
        """Copy the log of every process of the window into ``folder`` (made, emptied first).

        Parameters
        ----------
        folder : pathlib.Path
            Where the copies go, as ``<name>-<pid>.log``.

        Returns
        -------
        list of pathlib.Path
            The copies, in start order; empty (and no folder made) when the window has no process.
        """
        children = self.processes()
        if not children:
            return []
        shutil.rmtree(folder, ignore_errors=True)
        folder.mkdir(parents=True)
        copies = []
        for child in children:
            child.log.flush()
            copies.append(Path(shutil.copyfile(child.log.name, folder / f"{child.name}-{child.pid}.log")))
        return copies


class NodeProcess(ChildProcess):
    """A node of the suite started from its console script.

    Parameters
    ----------
    executable : str
        Console script (``dexter_driver``, ``dexter_planner``, ``dexter_controller``).
    params : dict, optional
        ROS parameters, passed as ``-p key:=value``.
    extra_args : sequence of str
        Arguments before the ``--ros-args`` of the log level and parameters (e.g. a remap section).
    log_level : str
        ROS log level of the node.
    """

    def __init__(self, executable, params=None, extra_args=(), log_level="warn"):
        args = [BIN / executable, *extra_args, "--ros-args", "--log-level", log_level]
        for key, value in (params or {}).items():
            args += ["-p", f"{key}:={value}"]
        super().__init__(args, executable)
        NODE_STARTS[executable] += 1
