"""Helpers for integration tests: nodes started from their console scripts, and an rclpy client.

The environment (fresh ROS_DOMAIN_ID, loopback discovery) is set by conftest.py
before rclpy is imported, and inherited by every node started here.
"""

import os
import signal
import subprocess
import sys
import tempfile
import threading
import time
from pathlib import Path

BIN = Path(sys.executable).parent


class NodeProcess:
    """A Dexter node started from its console script, with its output kept in a log file."""

    def __init__(self, executable, params=None, extra_args=()):
        self.name = executable
        self.log = tempfile.NamedTemporaryFile("w+", prefix=f"{executable}-", suffix=".log", delete=False)
        args = [str(BIN / executable), *extra_args, "--ros-args", "--log-level", "warn"]
        for key, value in (params or {}).items():
            args += ["-p", f"{key}:={value}"]
        self.process = subprocess.Popen(args, stdout=self.log, stderr=subprocess.STDOUT, env=os.environ.copy(),
                                        start_new_session=True)

    def output(self):
        """Everything the node printed so far."""
        self.log.flush()
        return Path(self.log.name).read_text(errors="replace")

    def alive(self):
        return self.process.poll() is None

    def stop(self, timeout=10.0):
        """SIGINT, then SIGKILL if it does not exit in time; returns the exit code."""
        if self.process.poll() is None:
            self.process.send_signal(signal.SIGINT)
            try:
                self.process.wait(timeout)
            except subprocess.TimeoutExpired:
                os.killpg(self.process.pid, signal.SIGKILL)
                self.process.wait(timeout)
        return self.process.returncode

    def kill(self):
        """Kill at once, as a crash would."""
        if self.process.poll() is None:
            os.killpg(self.process.pid, signal.SIGKILL)
            self.process.wait(10.0)


class RosClient:
    """An rclpy node spun in a background thread; calls wait on futures, never spin_until_future_complete."""

    def __init__(self, name="dexter_test_client"):
        import rclpy
        from rclpy.executors import SingleThreadedExecutor

        self._rclpy = rclpy
        self.node = rclpy.create_node(name)
        self.executor = SingleThreadedExecutor()
        self.executor.add_node(self.node)
        self._thread = threading.Thread(target=self.executor.spin, daemon=True)
        self._thread.start()
        self._clients = {}

    def call(self, srv_type, name, request=None, timeout=30.0):
        """Call a service and return its response (waits for the service first)."""
        key = (srv_type, name)
        if key not in self._clients:
            self._clients[key] = self.node.create_client(srv_type, name)
        client = self._clients[key]
        if not client.wait_for_service(timeout_sec=timeout):
            raise TimeoutError(f"service {name} not available after {timeout} s")
        done = threading.Event()
        future = client.call_async(request if request is not None else srv_type.Request())
        future.add_done_callback(lambda _: done.set())
        if not done.wait(timeout):
            raise TimeoutError(f"service {name} did not answer within {timeout} s")
        return future.result()

    def call_until_answered(self, srv_type, name, timeout=30.0, attempt_timeout=5.0):
        """Call a read-only service until an answer arrives, for the first call to a just-started server.

        DDS can drop the response of a call made while a new client and server are still matching
        their endpoints; a read is safe to repeat. Never for moves, which must not be sent twice.
        """
        last = None
        for _ in range(max(1, int(timeout / attempt_timeout))):
            try:
                return self.call(srv_type, name, timeout=attempt_timeout)
            except TimeoutError as error:
                last = error
        raise last

    def collect(self, msg_type, topic, depth=1000):
        """Subscribe and keep every message received in a list (returned)."""
        from rclpy.qos import QoSProfile, ReliabilityPolicy

        received = []
        self.node.create_subscription(msg_type, topic, received.append,
                                      QoSProfile(depth=depth, reliability=ReliabilityPolicy.RELIABLE))
        return received

    def publisher(self, msg_type, topic):
        from rclpy.qos import QoSProfile, ReliabilityPolicy

        return self.node.create_publisher(msg_type, topic, QoSProfile(depth=10, reliability=ReliabilityPolicy.RELIABLE))

    def close(self):
        self.executor.shutdown()
        self.node.destroy_node()


def wait_until(predicate, timeout, interval=0.01, what="condition"):
    """Poll ``predicate`` until true; raise with ``what`` after ``timeout`` wall seconds."""
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        if predicate():
            return
        time.sleep(interval)
    raise TimeoutError(f"timed out after {timeout} s waiting for {what}")


def stamp_s(msg):
    """Stamp of a message (its header's, or its own ``stamp`` field) in seconds."""
    stamp = msg.header.stamp if hasattr(msg, "header") else msg.stamp
    return stamp.sec + 1e-9 * stamp.nanosec
