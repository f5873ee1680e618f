"""Client processes that call the read services flat out, and the counts of what they got back.

Each worker is its own process (``python -m dexter_testing.read_load``) with its own rclpy
context, so that N workers load the server like N separate users and not like N threads sharing
one GIL. A worker makes one call at a time, as fast as answers come, alternating between its
services. Start-up is synchronised through files: every worker announces itself ready (its first
answer received: endpoints matched), then waits for the go file, so that the measured window
holds no discovery.

A request counts as

- *answered* when its response arrives within ``timeout`` s (round trip kept),
- a *timeout* when it does not (the worker then moves on to the next request),
- *late* when a timed-out request's response arrives before the end of the grace period,
- *lost* when it never arrives at all (``timeouts - late``),
- a *failure* when the answer says ``success: false`` or carries a non-finite or missing value.
"""

import argparse
import json
import math
import os
import sys
import tempfile
import threading
import time
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from .processes import ChildProcess

#: Failure messages a worker keeps (the others are only counted).
KEPT_MESSAGES = 5
#: QoS choices of a worker's clients.
QOS_CHOICES = ("keep-all", "default")


@dataclass
class LoadCounts:
    """What a set of workers sent and received."""

    requests: int = 0
    answered: int = 0
    timeouts: int = 0
    late: int = 0
    failures: int = 0
    messages: list = field(default_factory=list)
    round_trips_ms: list = field(default_factory=list)
    workers: int = 0
    elapsed_s: float = 0.0

    @property
    def lost(self):
        """Requests never answered, not even within the grace period."""
        return self.timeouts - self.late

    def percentile(self, q):
        """``q``-th percentile of the round trips, ms (NaN when there are none)."""
        return float(np.percentile(self.round_trips_ms, q)) if self.round_trips_ms else float("nan")

    def add(self, result):
        """Add one worker's result (the dict it wrote)."""
        self.workers += 1
        for key in ("requests", "answered", "timeouts", "late", "failures"):
            setattr(self, key, getattr(self, key) + int(result[key]))
        self.messages += result["messages"][:KEPT_MESSAGES]
        self.round_trips_ms += result["round_trips_ms"]
        self.elapsed_s = max(self.elapsed_s, float(result["elapsed_s"]))


def _bad_values(response):
    """Why an answer with ``success: true`` is still wrong, or ""."""
    values = list(getattr(response, "q", [])) or list(response.p) + [response.elbow]
    if not values or not all(math.isfinite(v) for v in values):
        return f"success: true with values {values}"
    return ""


def run_worker(services, duration_s, qos, timeout_s, ready_file, go_file, out_file, start_timeout_s=120.0):
    """The worker's body: wait to be ready and for the go file, call for ``duration_s`` s, write the counts."""
    import rclpy

    from dexter_common.topics import SERVICE_QOS
    from dexter_interfaces.srv import ReadArmC, ReadArmQ

    from .client import RosClient

    rclpy.init()
    client = RosClient(f"dexter_read_load_{os.getpid()}", service_qos=SERVICE_QOS if qos == "keep-all" else None)
    types = [ReadArmC if name.endswith("read_arm_c") else ReadArmQ for name in services]
    try:
        handles = [client.service(srv_type, name, timeout=start_timeout_s) for srv_type, name in zip(types, services)]
        for srv_type, name in zip(types, services):  # the first answer can be lost while endpoints match
            client.call_until_answered(srv_type, name, timeout=start_timeout_s)
        Path(ready_file).write_text(str(os.getpid()))
        deadline = time.monotonic() + start_timeout_s
        while not Path(go_file).exists():
            if time.monotonic() > deadline:
                raise TimeoutError(f"no go file {go_file} after {start_timeout_s} s")
            time.sleep(0.005)
        counts = dict(requests=0, answered=0, timeouts=0, late=0, failures=0, messages=[], round_trips_ms=[])
        pending = []
        start = time.monotonic()
        end = start + duration_s
        i = 0
        while time.monotonic() < end:
            k = i % len(handles)
            i += 1
            done = threading.Event()
            t0 = time.perf_counter()
            future = handles[k].call_async(types[k].Request())
            future.add_done_callback(lambda _, done=done: done.set())
            counts["requests"] += 1
            if not done.wait(timeout_s):
                counts["timeouts"] += 1
                pending.append(future)
                continue
            counts["round_trips_ms"].append(round(1e3 * (time.perf_counter() - t0), 4))
            counts["answered"] += 1
            response = future.result()
            problem = _bad_values(response) if response.success else response.message
            if not response.success or problem:
                counts["failures"] += 1
                if len(counts["messages"]) < KEPT_MESSAGES:
                    counts["messages"].append(f"{services[k]}: {problem}")
        elapsed = time.monotonic() - start
        grace_end = time.monotonic() + timeout_s
        while pending and time.monotonic() < grace_end and not all(f.done() for f in pending):
            time.sleep(0.05)
        counts["late"] = sum(f.done() for f in pending)
        counts["elapsed_s"] = elapsed
        Path(out_file).write_text(json.dumps(counts))
    finally:
        client.close()
        rclpy.try_shutdown()


class ReadLoad:
    """N worker processes against the read services of one server.

    Parameters
    ----------
    services : sequence of str
        Full service names (``.../read_arm_q`` or ``.../read_arm_c``), called in turn by each worker.
    workers : int
        Number of client processes.
    duration_s : float
        Wall seconds of calling (a load, not a correctness timing: the results are counts).
    qos : str
        ``"keep-all"`` (``dexter_common.topics.SERVICE_QOS``) or ``"default"`` (rclpy's keep-last 10).
    timeout_s : float
        Wall seconds after which a request counts as unanswered (and the grace period for late answers).
    """

    def __init__(self, services, workers=8, duration_s=60.0, qos="keep-all", timeout_s=5.0):
        if qos not in QOS_CHOICES:
            raise ValueError(f"qos must be one of {QOS_CHOICES}, got {qos!r}")
        self.dir = Path(tempfile.mkdtemp(prefix="dexter-read-load-"))
        self.go_file = self.dir / "go"
        self.duration_s = float(duration_s)
        self.timeout_s = float(timeout_s)
        self.children = []
        for k in range(int(workers)):
            args = [sys.executable, "-m", "dexter_testing.read_load", "--services", ",".join(services),
                    "--duration", self.duration_s, "--qos", qos, "--timeout", self.timeout_s,
                    "--ready", self.dir / f"ready{k}", "--go", self.go_file, "--out", self.dir / f"out{k}.json"]
            self.children.append(ChildProcess(args, f"read_load{k}"))

    def _files(self, prefix, suffix=""):
        return [self.dir / f"{prefix}{k}{suffix}" for k in range(len(self.children))]

    def _wait_files(self, files, timeout, what):
        deadline = time.monotonic() + timeout
        while not all(f.exists() for f in files):
            dead = [c for c, f in zip(self.children, files) if not c.alive() and not f.exists()]
            if dead:
                raise RuntimeError(f"read-load worker {dead[0].name} exited before {what}:\n{dead[0].output()}")
            if time.monotonic() > deadline:
                raise TimeoutError(f"read-load workers not {what} after {timeout} s")
            time.sleep(0.05)

    def wait_ready(self, timeout=180.0):
        """Until every worker has had its first answer."""
        self._wait_files(self._files("ready"), timeout, "ready")

    def go(self):
        """Release every worker at once; returns the wall time of the release (monotonic s)."""
        self.go_file.write_text("go")
        return time.monotonic()

    def results(self, timeout=None):
        """Wait for every worker's counts and add them up (:class:`LoadCounts`)."""
        timeout = timeout if timeout is not None else self.duration_s + 2 * self.timeout_s + 60.0
        self._wait_files(self._files("out", ".json"), timeout, "done")
        total = LoadCounts()
        for f in self._files("out", ".json"):
            total.add(json.loads(f.read_text()))
        for child in self.children:
            child.stop(timeout=10.0)
        return total

    def stop(self):
        """Stop every worker still running."""
        for child in self.children:
            child.stop(timeout=5.0)


def main(argv=None):
    """Entry of ``python -m dexter_testing.read_load`` (one worker)."""
    parser = argparse.ArgumentParser(prog="dexter_testing.read_load", description=__doc__.split("\n\n")[0])
    parser.add_argument("--services", required=True, help="comma-separated full service names")
    parser.add_argument("--duration", type=float, required=True, help="wall seconds of calling")
    parser.add_argument("--qos", choices=QOS_CHOICES, default="keep-all")
    parser.add_argument("--timeout", type=float, default=5.0, help="wall seconds without an answer = timeout")
    parser.add_argument("--ready", required=True)
    parser.add_argument("--go", required=True)
    parser.add_argument("--out", required=True)
    args = parser.parse_args(argv)
    run_worker(args.services.split(","), args.duration, args.qos, args.timeout, args.ready, args.go, args.out)
    return 0


if __name__ == "__main__":
    sys.exit(main())
