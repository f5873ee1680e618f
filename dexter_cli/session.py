"""One rclpy node for a ``dexter`` command: service calls, the move action, subscriptions.

The node has a context of its own (no rclpy signal handlers: Ctrl-C reaches
the command as KeyboardInterrupt, so that a move can stop the arm before it
exits) and an executor spun in a background thread; calls wait on futures.

A service or action that is not offered within :data:`DISCOVERY_TIMEOUT_S`
raises :class:`SuiteNotRunning` (exit code 3): the message says how to start
the suite.
"""

import os
import threading
import time

from dexter_common.ros_env import ensure_localhost_discovery
from dexter_common.spin_thread import call_in_spin_thread

#: Wall seconds to wait for a service or action of the suite to be discovered.
DISCOVERY_TIMEOUT_S = 3.0
#: Wall seconds to wait more when part of the suite was seen (discovery slowed down by a busy machine).
SLOW_DISCOVERY_TIMEOUT_S = 30.0
#: Wall seconds an attempt of a repeatable call (read, stop) waits before it is sent again.
ATTEMPT_TIMEOUT_S = 2.0

START_HINT = "start it with `dexter up` (or `make run`)"


class SuiteNotRunning(Exception):
    """The suite (or the part of it a command needs) does not answer."""


class CallFailed(Exception):
    """A service answered nothing in time although it is offered."""


def normalize_namespace(ns):
    """``dexter`` -> ``/dexter``; ``/a/b/`` -> ``/a/b``; ``/`` stays ``""`` (the root)."""
    ns = "/" + ns.strip().strip("/")
    return "" if ns == "/" else ns


class Session:
    """An rclpy node spinning in a background thread, for one command.

    Parameters
    ----------
    ns : str
        Namespace of the arm (``/dexter``); names given to the methods are relative to it
        unless they start with ``/``.
    name : str
        Node name prefix (the process id is appended: several commands may run at once).
    """

    def __init__(self, ns="/dexter", name="dexter_cli"):
        ensure_localhost_discovery()
        import rclpy
        from rclpy.context import Context
        from rclpy.executors import SingleThreadedExecutor

        self.ns = normalize_namespace(ns)
        self.context = Context()
        rclpy.init(context=self.context)
        self.node = rclpy.create_node(f"{name}_{os.getpid()}", context=self.context)
        self.executor = SingleThreadedExecutor(context=self.context)
        self.executor.add_node(self.node)
        self._thread = threading.Thread(target=self._spin, name="dexter-cli-executor", daemon=True)
        self._thread.start()
        self._clients = {}

    def _spin(self):
        from rclpy.executors import ExternalShutdownException

        try:
            self.executor.spin()
        except ExternalShutdownException:
            pass

    def in_spin_thread(self, fn, timeout=30.0):
        """Run ``fn()`` on the spinning thread and return its result (for ``ActionClient`` requests, see
        :mod:`dexter_common.spin_thread`)."""
        return call_in_spin_thread(self.executor, self._thread, fn, timeout)

    def name(self, relative):
        """Absolute name of ``relative`` in the arm's namespace."""
        return relative if relative.startswith("/") else f"{self.ns}/{relative}"

    # --- services ------------------------------------------------------------------

    def client(self, srv_type, name):
        """A (cached) service client of ``name`` that has been discovered, or SuiteNotRunning."""
        full = self.name(name)
        client = self._clients.get((srv_type, full))
        if client is None:
            client = self._clients[(srv_type, full)] = self.node.create_client(srv_type, full)
        self.discover(lambda timeout: client.wait_for_service(timeout_sec=timeout), f"service {full}")
        return client

    def suite_visible(self):
        """True when any node or the joint_states publisher of the arm's namespace has been discovered."""
        from dexter_common.topics import JOINT_STATES

        if self.node.count_publishers(self.name(JOINT_STATES)) > 0:
            return True
        return any(name.startswith(f"{self.ns}/") for name in self.node_names())

    def discover(self, wait, what):
        """Wait for an entity of the suite: ``wait(timeout)`` returns True once it is there.

        Nothing of the suite seen after ``DISCOVERY_TIMEOUT_S``: SuiteNotRunning. Part of it seen (a machine
        so busy that discovery is slow): wait up to ``SLOW_DISCOVERY_TIMEOUT_S`` more before giving up.
        """
        started = time.monotonic()
        if wait(DISCOVERY_TIMEOUT_S):
            return
        if self.suite_visible() and wait(SLOW_DISCOVERY_TIMEOUT_S):
            return
        raise SuiteNotRunning(f"no Dexter suite answers: {what} is not offered "
                              f"(waited {time.monotonic() - started:.0f} s); {START_HINT}")

    def call(self, srv_type, name, request=None, timeout=30.0, repeatable=False):
        """Call a service and return its response.

        Parameters
        ----------
        repeatable : bool
            The call may be sent again (reads, ``stop``): DDS can lose the answer of a call made
            while a new client is still being matched; each attempt waits ``ATTEMPT_TIMEOUT_S``.
        """
        client = self.client(srv_type, name)
        request = request if request is not None else srv_type.Request()
        attempt = ATTEMPT_TIMEOUT_S if repeatable else timeout
        deadline = time.monotonic() + timeout
        while True:
            future = client.call_async(request)
            if wait_future(future, min(attempt, max(deadline - time.monotonic(), 0.0))):
                return future.result()
            client.remove_pending_request(future)
            if time.monotonic() >= deadline:
                raise CallFailed(f"{self.name(name)} did not answer within {timeout:g} s")

    def parameters(self, node_name, names, timeout=10.0):
        """Values of parameters of a node of the suite (``rcl_interfaces`` ParameterValue list)."""
        from rcl_interfaces.srv import GetParameters

        response = self.call(GetParameters, f"{node_name}/get_parameters", GetParameters.Request(names=list(names)),
                             timeout=timeout, repeatable=True)
        return response.values

    # --- graph ---------------------------------------------------------------------

    def node_names(self):
        """Set of fully qualified node names seen in the graph."""
        return {f"{ns.rstrip('/')}/{name}" for name, ns in self.node.get_node_names_and_namespaces()}

    def close(self):
        """Destroy the node and shut its context down."""
        # The spinning thread must have left the executor before the context goes: a daemon thread
        # still inside rcl at interpreter exit ends the process with std::terminate.
        self.executor.shutdown(timeout_sec=2.0)
        self._thread.join(timeout=2.0)
        self.node.destroy_node()
        self.context.try_shutdown()


def wait_future(future, timeout):
    """Wait (interruptibly) until ``future`` is done or ``timeout`` wall seconds pass; True if done."""
    done = threading.Event()
    future.add_done_callback(lambda _: done.set())
    deadline = time.monotonic() + timeout
    while not done.is_set():
        remaining = deadline - time.monotonic()
        if remaining <= 0.0:
            return future.done()
        done.wait(min(remaining, 0.1))
    return True
