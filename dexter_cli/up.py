"""``dexter up``: start driver, planner and controller, wait until they serve, supervise, stop on Ctrl-C.

Each node runs from its console script (``dexter_driver``, ``dexter_planner``,
``dexter_controller``, found next to the ``dexter`` script, else run through
its entry point with this Python), in a process group of its own so that
Ctrl-C reaches only this supervisor, which then stops the nodes in order
(SIGINT, then SIGKILL after ``--stop-timeout``). Linux sends each node
SIGTERM if the supervisor dies. Arguments after ``--ros-args`` go to every
node; ``--fast`` adds ``-p mode:=fast`` to the driver's (a parameter of the
driver only: the controller has a ``mode`` of its own).

Exit codes: 0 stopped by Ctrl-C/SIGTERM after a clean shutdown; 1 a node
died (named) or the suite did not become ready within ``--timeout``.
"""

import ctypes
import importlib.metadata
import os
import shutil
import signal
import subprocess
import sys
import time
from pathlib import Path

from .common import EXIT_FAILED, EXIT_OK, positive_float
from .session import normalize_namespace

#: (role, console script) of the suite's nodes, in start order.
NODES = (("driver", "dexter_driver"), ("planner", "dexter_planner"), ("controller", "dexter_controller"))
POLL_S = 0.2
_PR_SET_PDEATHSIG = 1


def add_parser(sub, ros):
    """Register ``up``."""
    parser = sub.add_parser(
        "up", parents=[ros], help="start driver, planner and controller; Ctrl-C stops them",
        description="Start the Dexter suite (driver, planner, controller) from their entry points, wait until "
        "the services and the move_arm action answer, print where they are, and supervise the nodes until "
        "Ctrl-C. If a node dies, the others are stopped and the exit code is 1; if the driver quits cleanly "
        "(set_simulation_state STATE_QUITTING), the others are stopped and the exit code is 0. Arguments after "
        "--ros-args are "
        "passed to every node (e.g. --ros-args -p config:=/path/robot.yaml).",
        epilog="exit codes: 0 stopped cleanly by Ctrl-C or by the driver quitting; 1 a node died or the suite did not "
        "start")
    parser.add_argument("--fast", action="store_true",
                        help="driver in fast mode (steps as fast as it can, publishes /clock)")
    parser.add_argument("--timeout", type=positive_float, default=60.0, metavar="S",
                        help="wall seconds to wait for the suite to answer (default 60)")
    parser.add_argument("--stop-timeout", type=positive_float, default=10.0, metavar="S",
                        help="wall seconds a node gets to exit after SIGINT before SIGKILL (default 10)")
    parser.set_defaults(run=run, subparser=parser)


def node_command(script):
    """Command line that runs a node's console script (next to ``dexter``, else its entry point)."""
    for directory in (Path(sys.argv[0]).resolve().parent, Path(sys.executable).parent):
        found = shutil.which(script, path=str(directory))
        if found:
            return [found]
    entry = next((e for e in importlib.metadata.entry_points(group="console_scripts") if e.name == script), None)
    if entry is None:
        raise FileNotFoundError(f"{script} is not installed (no console script, no entry point)")
    module, _, attr = entry.value.partition(":")
    return [sys.executable, "-c", f"import sys; from {module} import {attr} as main; sys.exit(main())"]


def _die_with_parent():
    """In the child before exec: SIGTERM when the supervisor dies (Linux); SIGINT not ignored.

    A supervisor started in the background of a non-interactive shell inherits SIGINT ignored,
    and so would the nodes: the stop below sends them SIGINT.
    """
    signal.signal(signal.SIGINT, signal.SIG_DFL)
    try:
        ctypes.CDLL(None, use_errno=True).prctl(_PR_SET_PDEATHSIG, signal.SIGTERM)
    except (OSError, AttributeError):
        pass


def namespace_of(ros_args, default):
    """The namespace a ``-r __ns:=/x`` in the ROS arguments gives the nodes, else ``default``."""
    for i, arg in enumerate(ros_args):
        value = None
        if arg in ("-r", "--remap") and i + 1 < len(ros_args):
            value = ros_args[i + 1]
        elif arg.startswith("__ns:="):
            value = arg
        if value is not None and value.startswith("__ns:="):
            return value.split(":=", 1)[1]
    return default


class Suite:
    """The three node processes."""

    def __init__(self, ros_args, own_args=None):
        self.processes = {}
        for role, script in NODES:
            args = node_command(script)
            node_args = [*ros_args, *(own_args or {}).get(script, [])]
            if node_args:
                args += ["--ros-args", *node_args]
            self.processes[script] = subprocess.Popen(args, stdin=subprocess.DEVNULL, start_new_session=True,
                                                      preexec_fn=_die_with_parent)

    def dead(self):
        """(script, return code) of the first node that exited, or None."""
        for script, process in self.processes.items():
            code = process.poll()
            if code is not None:
                return script, code
        return None

    def stop(self, timeout):
        """SIGINT to every node (controller first), SIGKILL after ``timeout``; True if all exited cleanly."""
        clean = True
        for script in reversed(list(self.processes)):
            process = self.processes[script]
            if process.poll() is None:
                process.send_signal(signal.SIGINT)
        deadline = time.monotonic() + timeout
        for script, process in self.processes.items():
            try:
                process.wait(max(deadline - time.monotonic(), 0.1))
            except subprocess.TimeoutExpired:
                print(f"dexter up: {script} (pid {process.pid}) did not exit in {timeout:g} s; killing it",
                      file=sys.stderr)
                process.kill()
                process.wait()
                clean = False
            clean = clean and process.returncode in (0, -signal.SIGINT)
        return clean


def describe_exit(code):
    """'exited with code 1' or 'was killed by signal 9 (SIGKILL)'."""
    if code < 0:
        try:
            name = signal.Signals(-code).name
        except ValueError:
            name = "?"
        return f"was killed by signal {-code} ({name})"
    return f"exited with code {code}"


def _wait_ready(suite, ns, timeout):
    """Wait until the services, the action and all three nodes answer; returns "" or what is missing."""
    from dexter_common.topics import READ_ARM_Q
    from dexter_interfaces.srv import ReadArmQ

    from .move import Mover
    from .session import CallFailed, Session, SuiteNotRunning

    session = Session(ns, name="dexter_up")
    try:
        deadline = time.monotonic() + timeout
        missing = "the read_arm_q service"
        while time.monotonic() < deadline and suite.dead() is None:
            try:
                session.call(ReadArmQ, READ_ARM_Q, timeout=2.0, repeatable=True)
                missing = "the move_arm action"
                Mover(session).wait_ready()
                names = session.node_names()
                absent = [script for _, script in NODES if f"{session.ns}/{script}" not in names]
                if not absent:
                    return ""
                missing = "node " + ", ".join(absent)
            except (SuiteNotRunning, CallFailed):
                pass
            time.sleep(POLL_S)
        return missing
    finally:
        session.close()


def _print_ready(suite, ns, elapsed):
    from dexter_common import topics

    services = (topics.READ_ARM_Q, topics.READ_ARM_C, topics.MOVE_ARM_Q, topics.MOVE_ARM_C, topics.MOVE_ARM_C7,
                topics.STOP)
    pids = ", ".join(f"{script} (pid {p.pid})" for script, p in suite.processes.items())
    print(f"dexter up: suite ready in {elapsed:.1f} s: {pids}")
    print(f"  services  {' '.join(f'{ns}/{s}' for s in services)}")
    print(f"  action    {ns}/{topics.MOVE_ARM} (dexter_interfaces/action/MoveArm)")
    print(f"  topics    {ns}/{topics.JOINT_STATES} {ns}/{topics.EE_POSE} {ns}/{topics.MOTION_STATUS} "
          f"{topics.DIAGNOSTICS}")
    print(f"  try       dexter q --ns {ns}  |  dexter watch --ns {ns}  |  dexter move-q 20 10 50 10 40 0 30 0")
    print("Ctrl-C stops the suite.", flush=True)


def run(args, parser):
    """Start and supervise the suite; returns the exit code."""
    ros_args = list(args.ros_args)
    ns = normalize_namespace(namespace_of(ros_args, args.ns))
    if namespace_of(ros_args, None) is None and ns != "/dexter":
        ros_args += ["-r", f"__ns:={ns}"]
    own_args = {"dexter_driver": ["-p", "mode:=fast"]} if args.fast else {}
    os.environ.setdefault("ROS_AUTOMATIC_DISCOVERY_RANGE", "LOCALHOST")
    stopping = []

    def on_term(signum, frame):
        stopping.append(signum)
        raise KeyboardInterrupt

    signal.signal(signal.SIGTERM, on_term)
    started = time.monotonic()
    suite = Suite(ros_args, own_args)
    try:
        missing = _wait_ready(suite, ns, args.timeout)
        dead = suite.dead()
        if dead is None and missing:
            print(f"dexter up: the suite did not answer within {args.timeout:g} s ({missing} missing); stopping it",
                  file=sys.stderr)
            suite.stop(args.stop_timeout)
            return EXIT_FAILED
        if dead is None:
            _print_ready(suite, ns, time.monotonic() - started)
        while dead is None:
            time.sleep(POLL_S)
            dead = suite.dead()
        script, code = dead
        if script == "dexter_driver" and code == 0:
            # The driver was asked to quit (simulation state QUITTING): the whole suite ends, cleanly.
            print("dexter up: the driver quit; stopping the other nodes", file=sys.stderr)
            clean = suite.stop(args.stop_timeout)
            print("dexter up: stopped" + ("" if clean else " (not every node exited cleanly)"), file=sys.stderr)
            return EXIT_OK if clean else EXIT_FAILED
        print(f"dexter up: {script} (pid {suite.processes[script].pid}) {describe_exit(code)}; "
              "stopping the other nodes", file=sys.stderr)
        suite.stop(args.stop_timeout)
        return EXIT_FAILED
    except KeyboardInterrupt:
        print("dexter up: stopping the suite", file=sys.stderr)
        clean = suite.stop(args.stop_timeout)
        print("dexter up: stopped" + ("" if clean else " (not every node exited cleanly)"), file=sys.stderr)
        return EXIT_OK if clean else EXIT_FAILED
