"""Shared helpers of the ROS benchmarks: a private loopback DDS domain, node subprocesses, a client, tables.

Import this module before anything imports rclpy: :func:`setup_environment`
sets ``ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST`` and a private
``ROS_DOMAIN_ID`` (60-70) in ``os.environ``, which every process started
from here inherits.
"""

from __future__ import annotations

import atexit
import os
import random
import signal
import subprocess
import sys
import tempfile
import threading
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
BIN = Path(sys.executable).parent
DOMAINS = range(60, 71)

if str(ROOT) not in sys.path:
    sys.path.insert(0, str(ROOT))


def setup_environment(domain=None, probe=True):
    """Loopback-only discovery and a private, unused domain id (set in ``os.environ``); returns the id.

    ``domain`` None: the first id of 60-70 (random order) in which no node is seen within 3.5 s
    (other test sessions on this machine pick domains at random too). A given ``domain`` is
    only checked, with a warning when it is in use. Must run before ``rclpy.init``.
    """
    os.environ["ROS_AUTOMATIC_DISCOVERY_RANGE"] = "LOCALHOST"
    if domain is not None and int(domain) not in DOMAINS:
        raise SystemExit(f"ROS_DOMAIN_ID {domain} is outside the benchmarks' private range 60-70")
    candidates = [int(domain)] if domain is not None else random.SystemRandom().sample(list(DOMAINS), len(DOMAINS))
    chosen, busy = candidates[0], {}
    if probe:
        for d in candidates:
            others = _nodes_in_domain(d)
            if not others:
                chosen = d
                break
            busy[d] = others
        else:
            chosen = min(busy, key=lambda d: len(busy[d]))
            if domain is None:
                print(f"WARNING: every candidate domain is in use ({busy}); using {chosen}", file=sys.stderr)
        if domain is not None and busy:
            print(f"WARNING: ROS_DOMAIN_ID {chosen} is in use by {busy[chosen]}", file=sys.stderr)
    os.environ["ROS_DOMAIN_ID"] = str(chosen)
    return chosen


def _nodes_in_domain(domain, settle=3.5):
    """Node names visible in ``domain`` within ``settle`` s (a throw-away rclpy context; loopback discovery).

    A new participant here sees the others only after 2-3 s (their periodic announcements).
    """
    import rclpy
    from rclpy.context import Context

    context = Context()
    rclpy.init(context=context, domain_id=int(domain))
    try:
        node = rclpy.create_node("dexter_bench_probe", context=context)
        try:
            deadline = time.monotonic() + settle
            while True:
                others = [f"{ns.rstrip('/')}/{name}" for name, ns in node.get_node_names_and_namespaces()
                          if name != node.get_name()]
                if others or time.monotonic() > deadline:
                    return others
                time.sleep(0.1)
        finally:
            node.destroy_node()
    finally:
        context.try_shutdown()


def foreign_nodes(node, settle=1.0):
    """Names of nodes in the domain that this benchmark did not start (checked after ``settle`` s)."""
    time.sleep(settle)
    return [f"{ns.rstrip('/')}/{name}" for name, ns in node.get_node_names_and_namespaces()
            if name != node.get_name()]


# --- node subprocesses ------------------------------------------------------------------------------

_children = []
_all_children = []


def _kill_children():
    """At exit: stop what still runs; delete the logs of children that exited cleanly."""
    for child in list(_children):
        child.stop(timeout=5.0)
    for child in _all_children:
        if child.returncode == 0 and not child.problems():
            try:
                os.unlink(child.log.name)
            except OSError:
                pass


atexit.register(_kill_children)


class Child:
    """A process started by the benchmark (own session), its output kept in a log file."""

    def __init__(self, args, name):
        self.name = name
        self.args = [str(a) for a in args]
        self.log = tempfile.NamedTemporaryFile("w+", prefix=f"bench-{name}-", suffix=".log", delete=False)
        self.process = subprocess.Popen(self.args, stdout=self.log, stderr=subprocess.STDOUT, env=os.environ.copy(),
                                        start_new_session=True)
        self.returncode = None
        _children.append(self)
        _all_children.append(self)

    @classmethod
    def node(cls, executable, params=None, log_level="warn"):
        """A console script of the suite with ``-p key:=value`` parameters."""
        args = [BIN / executable, "--ros-args", "--log-level", log_level]
        for key, value in (params or {}).items():
            args += ["-p", f"{key}:={value}"]
        return cls(args, executable)

    @classmethod
    def python(cls, code, name):
        """``python -c code`` with this interpreter."""
        return cls([sys.executable, "-c", code], name)

    def output(self):
        self.log.flush()
        return Path(self.log.name).read_text(errors="replace")

    def alive(self):
        return self.process.poll() is None

    def stop(self, timeout=10.0):
        """SIGINT, then SIGKILL of its process group; returns the exit code."""
        if self.process.poll() is None:
            self.process.send_signal(signal.SIGINT)
            try:
                self.process.wait(timeout)
            except subprocess.TimeoutExpired:
                os.killpg(self.process.pid, signal.SIGKILL)
                self.process.wait(timeout)
        if self in _children:
            _children.remove(self)
        self.returncode = self.process.returncode
        return self.returncode

    def problems(self):
        """Lines of the log that look like errors or tracebacks."""
        keys = ("Traceback", "Error", "error:", "Exception", "exception")
        return [line for line in self.output().splitlines() if any(k in line for k in keys)]


# --- client --------------------------------------------------------------------------------------------


class Client:
    """An rclpy node spun by a SingleThreadedExecutor in a background thread.

    Service calls wait on the future with a threading.Event (add_done_callback),
    never with spin_until_future_complete.
    """

    def __init__(self, name="dexter_bench_client"):
        import rclpy
        from rclpy.executors import SingleThreadedExecutor

        self.node = rclpy.create_node(name)
        self.executor = SingleThreadedExecutor()
        self.executor.add_node(self.node)
        self._thread = threading.Thread(target=self.executor.spin, name="bench-executor", daemon=True)
        self._thread.start()

    def client(self, srv_type, name, timeout=30.0):
        client = self.node.create_client(srv_type, name)
        if not client.wait_for_service(timeout_sec=timeout):
            raise TimeoutError(f"service {name} not available after {timeout} s")
        return client

    @staticmethod
    def call(client, request, timeout=10.0):
        """One call; returns (response, wall seconds from call_async to the done callback)."""
        done = threading.Event()
        t0 = time.perf_counter()
        future = client.call_async(request)
        future.add_done_callback(lambda _: done.set())
        if not done.wait(timeout):
            raise TimeoutError(f"service {client.srv_name} did not answer within {timeout} s")
        return future.result(), time.perf_counter() - t0

    def close(self):
        self.executor.shutdown(timeout_sec=2.0)
        self._thread.join(timeout=2.0)
        self.node.destroy_node()


def wait_until(predicate, timeout, interval=0.02, what="condition"):
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        if predicate():
            return
        time.sleep(interval)
    raise TimeoutError(f"timed out after {timeout} s waiting for {what}")


def diagnostic_values(msg, name_prefix="/dexter/dexter_driver"):
    """key -> value of the first status of a DiagnosticArray whose name starts with ``name_prefix``."""
    for status in msg.status:
        if status.name.startswith(name_prefix):
            return {kv.key: kv.value for kv in status.values}
    return None


# --- figures -------------------------------------------------------------------------------------------


def pct(values, q):
    values = np.asarray(values, dtype=float)
    return float(np.percentile(values, q)) if values.size else float("nan")


def machine_line():
    import platform

    return (f"{platform.node()} | {platform.processor() or platform.machine()} | {os.cpu_count()} CPUs | "
            f"Python {platform.python_version()} | load {os.getloadavg()[0]:.2f}")
