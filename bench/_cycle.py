"""Where one state period of the lockstep goes, seen from outside the nodes (no node is changed).

Two sources:

- :class:`Timeline`: the bench's own raw subscriptions to ``joint_states`` and
  ``joint_command`` keep, for every message, its stamp and the DDS *source
  timestamp* (the writer's clock at the write, in the message info). On one
  machine the driver's and the controller's writes share a clock, so for a
  state k and the command answering it: controller leg = command written - state
  written (hop + controller take, compute, publish), driver leg = next state
  written - command written (hop + driver take, 4 steps, publish).
- :class:`Profile`: ``py-spy record`` of the driver and the controller during
  one move (sampling, no change to the nodes), its stacks sorted into the
  parts of the cycle; a part's share of its thread's samples times the wall
  time per state is its time per state. The hops are what the legs leave.

Beside them, the CPU time of each thread of the two nodes (``/proc``): the
sampled wall time of a part less its CPU is time its thread waited for a CPU
or the GIL there.
"""

import os
import shutil
import statistics
import sys
import tempfile
import time
from collections import Counter
from pathlib import Path

from dexter_testing.transport_floor import raw_stamp_ns

#: py-spy's sampling rate, Hz: enough samples in a move for shares to a few percent, and less load on the
#: machine than its default 100 Hz x 10.
PROFILE_RATE_HZ = 400

#: The parts of the driver's servo-loop thread: a stack is the first of these functions (py-spy's qualified
#: name and file) found in it, in this order.
DRIVER_PARTS = (
    ("steps", ("ServoCycle.step", "servo_cycle.py")),
    ("publish", ("ServoLoop.publish_state", "servo_loop.py")),
    ("take", ("ServoLoop.take", "servo_loop.py")),
    ("wait for the command", ("ServoLoop.for_command", "servo_loop.py")),
    ("paused / paced", ("ServoLoop.for_book", "servo_loop.py")),
    ("paused / paced", ("Pacer.pace", "pacing.py")),
)
#: The parts of the controller's joint_states thread (``StateIntake._loop``: it takes each state, tracks it and
#: publishes the command), looked for in this order.
CONTROLLER_PARTS = (
    ("idle", ("EntityWaitSet.wait", "rcl_wait.py")),
    ("take", ("take_message", "rcl_wait.py")),
    ("take", ("read_joint_state", "state_intake.py")),
    ("compute", ("Tracker.update", "tracking.py")),
    ("publish", ("CommandBytes.pack", "messages.py")),
    ("publish", ("Publisher.publish", "publisher.py")),
)


class Timeline:
    """Stamp, source timestamp and receive time of every ``joint_states`` and ``joint_command`` seen.

    Parameters
    ----------
    client : dexter_testing.client.RosClient
        The bench's client node (its executor thread fills the lists).
    namespace : str
        The suite's namespace.
    commands : bool
        Also subscribe to ``joint_command`` (one more reader for the controller's publisher).
    """

    def __init__(self, client, namespace, commands=True):
        from rclpy.qos import QoSProfile, ReliabilityPolicy
        from sensor_msgs.msg import JointState

        from dexter_interfaces.msg import JointCommand

        #: (stamp ns, source timestamp ns, receive time, monotonic s) of every state.
        self.states = []
        #: (stamp ns, source timestamp ns) of every command.
        self.commands = []
        qos = QoSProfile(depth=100, reliability=ReliabilityPolicy.BEST_EFFORT)
        client.node.create_subscription(
            JointState, f"{namespace}/joint_states",
            lambda data, info: self.states.append((raw_stamp_ns(data), info["source_timestamp"],
                                                   time.monotonic())),
            qos, raw=True)
        if commands:
            client.node.create_subscription(
                JointCommand, f"{namespace}/joint_command",
                lambda data, info: self.commands.append((raw_stamp_ns(data), info["source_timestamp"])),
                QoSProfile(depth=1000, reliability=ReliabilityPolicy.RELIABLE), raw=True)

    def legs(self, first_state, first_command, start_ns, end_ns, period_ns):
        """Wall time of each lockstep period of a motion, and its two legs, ns.

        Parameters
        ----------
        first_state, first_command : int
            Index of the motion's first state / command in :attr:`states` / :attr:`commands`.
        start_ns, end_ns : int
            Stamps of the motion's start and end (states outside are left out).
        period_ns : int
            Sim time between two states, ns.

        Returns
        -------
        list of tuple
            ``(period, controller leg, driver leg)`` for every state k of the motion whose command and
            state k + 1 were seen.
        """
        written = {}
        for stamp, source, _ in self.states[first_state:]:
            if start_ns <= stamp <= end_ns:
                written.setdefault(stamp, source)
        answered = {}
        for stamp, source in self.commands[first_command:]:
            answered.setdefault(stamp, source)
        legs = []
        for stamp, state_written in written.items():
            following, command_written = written.get(stamp + period_ns), answered.get(stamp)
            if following is None or command_written is None:
                continue
            legs.append((following - state_written, command_written - state_written, following - command_written))
        return legs

    def states_between(self, t0, t1):
        """Number of states received between monotonic times ``t0`` and ``t1``."""
        return sum(1 for _, _, received in self.states if t0 <= received <= t1)


def py_spy():
    """The py-spy executable (beside this interpreter, else on PATH), or None."""
    beside = Path(sys.executable).parent / "py-spy"
    return str(beside) if beside.exists() else shutil.which("py-spy")


def classify(stack, parts, root):
    """The part of one sampled stack: the first of ``parts`` (name, (function, file)) found from the thread's
    root outwards; ``root`` names the part of a stack with none (None: the stack is not the thread's)."""
    frames = stack.split(";")
    for name, (function, filename) in parts:
        for frame in frames:
            if frame.startswith(function + " (") and f"{filename}:" in frame:
                return name
    return root


class Profile:
    """``py-spy record`` of some processes, started now, read by :meth:`stop`.

    Parameters
    ----------
    pids : dict
        ``{name: pid}`` of the processes to sample.
    keep : pathlib.Path, optional
        Folder to copy py-spy's collapsed stacks to, as ``<prefix><name>.txt``.
    prefix : str
        Prefix of the copies' names.
    """

    def __init__(self, pids, keep=None, prefix=""):
        from dexter_testing.processes import ChildProcess

        executable = py_spy()
        if executable is None:
            raise FileNotFoundError("py-spy is not installed (requirements-bench.txt)")
        self._folder = Path(tempfile.mkdtemp(prefix="dexter-profile-"))
        self._records = {}
        self._keep, self._prefix = keep, prefix
        for name, pid in pids.items():
            output = self._folder / f"{name}.txt"
            process = ChildProcess([executable, "record", "--pid", pid, "--rate", PROFILE_RATE_HZ, "--format", "raw",
                                    "--idle", "--threads", "--nonblocking", "--output", output], f"py-spy-{name}")
            self._records[name] = (process, output)
        time.sleep(0.5)  # py-spy attaches and starts sampling
        self.started = time.monotonic()
        self.stopped = None

    def stop(self):
        """Stop sampling; returns ``{name: Counter of collapsed stacks -> samples}``."""
        self.stopped = time.monotonic()
        stacks = {}
        for name, (process, output) in self._records.items():
            process.stop(timeout=20.0)
            counts = Counter()
            if output.exists():
                for line in output.read_text().splitlines():
                    stack, _, count = line.rpartition(" ")
                    if stack:
                        counts[stack] += int(count)
            stacks[name] = counts
            if self._keep is not None and output.exists():
                self._keep.mkdir(parents=True, exist_ok=True)
                shutil.copyfile(output, self._keep / f"{self._prefix}{name}.txt")
        shutil.rmtree(self._folder, ignore_errors=True)
        return stacks


def thread_parts(counts, thread_marker, parts, root):
    """``(Counter of part -> samples, total samples)`` of the thread whose stacks contain ``thread_marker``."""
    shares, total = Counter(), 0
    for stack, count in counts.items():
        if thread_marker not in stack:
            continue
        total += count
        shares[classify(stack, parts, root)] += count
    return shares, total


def per_state_us(shares, total, wall_s, states):
    """``{part: us per state}``: each part's share of the thread's samples times the wall time per state."""
    if not total or not states:
        return {}
    return {part: 1e6 * count / total * wall_s / states for part, count in shares.items()}


def driver_profile(counts):
    """The driver's loop thread (stacks through ``ServoLoop._run``), by part; the publish split into the
    joint_states write and the rest of the state's publishing (/clock, the optional streams)."""
    shares, total = thread_parts(counts, "ServoLoop._run (", DRIVER_PARTS, "loop, other")
    if shares.get("publish"):
        ends = tuple(f"servo_loop.py:{line})" for line in
                     _lines_with("dexter_driver.servo.servo_loop", "self.joint_state_pub.publish("))

        def writing(stack):
            return any(frame.startswith("ServoLoop.publish_state (") and frame.endswith(ends)
                       for frame in stack.split(";"))

        write = sum(count for stack, count in counts.items() if "ServoLoop._run (" in stack and writing(stack))
        shares["publish joint_states"] = write
        shares["publish, rest"] = shares.pop("publish") - write
    return shares, total


def controller_profile(counts):
    """The controller's joint_states thread (stacks through ``StateIntake._loop``), by part: the take of a state
    (raw bytes and their reading), the tracker's compute, the command's packing and publish, the rest of the
    state's handling, and idle (blocked in the wait set). Requests, trajectories and timers run on the executor
    thread, apart from the state period's path."""
    return thread_parts(counts, "StateIntake._loop (", CONTROLLER_PARTS, "state handling, other")


def _lines_with(module, text):
    """Line numbers of the lines of ``module`` (a module name; its source is read, not imported) that contain
    ``text``: where py-spy's stacks show that call."""
    import importlib.util

    lines = Path(importlib.util.find_spec(module).origin).read_text().splitlines()
    return [i + 1 for i, line in enumerate(lines) if text in line]


def thread_cpu(pid):
    """``{tid: (name, CPU s)}`` of every thread of process ``pid`` now (empty once it is gone): the time on a CPU
    from ``/proc/<pid>/task/<tid>/schedstat`` (ns; ``stat``'s clock ticks, 10 ms, are too coarse for a thread
    over a move)."""
    threads = {}
    for task in Path(f"/proc/{pid}/task").glob("*"):
        try:
            comm = (task / "comm").read_text().strip()
            on_cpu_ns = int((task / "schedstat").read_text().split()[0])
        except (OSError, ValueError, IndexError):
            continue
        threads[int(task.name)] = (comm, on_cpu_ns * 1e-9)
    return threads


def add_thread_cpu(total, before, after):
    """Add to ``total`` (``{tid: (name, s)}``) the CPU each thread used from ``before`` to ``after``."""
    for tid, (name, seconds) in after.items():
        spent = seconds - before.get(tid, (name, 0.0))[1]
        total[tid] = (name, total.get(tid, (name, 0.0))[1] + spent)


def thread_groups(total, pid, loop=False):
    """CPU s of ``total`` (``{tid: (name, s)}``) by group: the main thread (the executor), the middleware's
    (``dds.*``), the other threads; with ``loop``, the busiest of those apart (the driver's servo loop). Groups
    of less than a millisecond are left out."""
    groups = Counter()
    python = {tid: s for tid, (name, s) in total.items() if tid != pid and not name.startswith("dds.")}
    busiest = max(python, key=python.get) if python and loop else None
    for tid, (name, seconds) in total.items():
        if tid == pid:
            groups["main thread"] += seconds
        elif name.startswith("dds."):
            groups["DDS threads"] += seconds
        elif tid == busiest:
            groups["the servo loop"] += seconds
        else:
            groups["other threads"] += seconds
    return {group: seconds for group, seconds in groups.items() if seconds >= 1e-3}


def mean_us(values_ns):
    """Mean of ``values_ns`` in us (NaN when empty)."""
    return statistics.fmean(values_ns) * 1e-3 if values_ns else float("nan")


def median_us(values_ns):
    """Median of ``values_ns`` in us (NaN when empty)."""
    return statistics.median(values_ns) * 1e-3 if values_ns else float("nan")


def load_line():
    """The load averages (1, 5, 15 min) and the CPU count, as printed beside the figures."""
    return f"load average {' '.join(f'{v:.2f}' for v in os.getloadavg())} on {os.cpu_count()} CPUs"
