"""An rclpy client node spun in a background thread, and helpers that wait on what it receives.

Service calls wait on the future with a ``threading.Event`` set by its done callback, never
with ``spin_until_future_complete`` (about 13 ms per call here against well under 1 ms).
"""

import threading
import time


class RosClient:
    """An rclpy node whose executor spins in a daemon thread until :meth:`close`.

    Parameters
    ----------
    name : str
        Node name.
    context : rclpy.context.Context, optional
        Context (default: the global one, initialised by the caller).
    service_qos : rclpy.qos.QoSProfile, optional
        QoS of every service client it creates (default: rclpy's services default, keep-last 10);
        ``dexter_common.topics.SERVICE_QOS`` for the keep-all history the driver's services use.
    """

    def __init__(self, name="dexter_test_client", context=None, service_qos=None):
        import rclpy
        from rclpy.executors import SingleThreadedExecutor

        self.node = rclpy.create_node(name, context=context, start_parameter_services=False)
        self.executor = SingleThreadedExecutor(context=context)
        self.executor.add_node(self.node)
        self._stop = threading.Event()
        self._clients = {}
        self._publishers = {}
        self._service_qos = service_qos
        self._thread = threading.Thread(target=self._spin, name=f"{name}-executor", daemon=True)
        self._thread.start()

    def _spin(self):
        from rclpy.executors import ExternalShutdownException

        # spin_once in a loop so that close() ends the thread before the executor goes away.
        try:
            while not self._stop.is_set() and self.node.context.ok():
                self.executor.spin_once(timeout_sec=0.05)
        except ExternalShutdownException:
            pass

    def in_spin_thread(self, fn, timeout=30.0):
        """Run ``fn()`` on the spinning thread and return its result (for ``ActionClient`` requests, see
        :mod:`dexter_common.spin_thread`)."""
        from dexter_common.spin_thread import call_in_spin_thread

        return call_in_spin_thread(self.executor, self._thread, fn, timeout)

    def service(self, srv_type, name, timeout=30.0):
        """The (cached) client of service ``name``, once the service is available."""
        key = (srv_type, name)
        client = self._clients.get(key)
        if client is None:
            qos = {} if self._service_qos is None else {"qos_profile": self._service_qos}
            client = self._clients[key] = self.node.create_client(srv_type, name, **qos)
        if not client.wait_for_service(timeout_sec=timeout):
            raise TimeoutError(f"service {name} not available after {timeout} s")
        return client

    def timed_call(self, srv_type, name, request=None, timeout=30.0):
        """Call a service; returns ``(response, wall s from call_async to the done callback)``."""
        client = self.service(srv_type, name, timeout)
        done = threading.Event()
        started = time.perf_counter()
        future = client.call_async(request if request is not None else srv_type.Request())
        future.add_done_callback(lambda _: done.set())
        if not done.wait(timeout):
            raise TimeoutError(f"service {name} did not answer within {timeout} s")
        return future.result(), time.perf_counter() - started

    def call(self, srv_type, name, request=None, timeout=30.0):
        """Call a service (waiting for it first) and return its response."""
        return self.timed_call(srv_type, name, request, timeout)[0]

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

    def collect(self, msg_type, topic, depth=1000, reliable=True, transform=None, matched=False, timeout=30.0):
        """Subscribe and keep every message received (or ``transform(msg)`` of it) in the list returned.

        ``list.append`` is atomic, so the caller may read the list while the executor fills it. With
        ``matched``, return only once a publisher is matched with the subscription (up to ``timeout`` wall
        seconds): a publisher in the graph is not yet a matched one, and what it publishes before the match
        never reaches a volatile reader (seen on a loaded machine: a whole second of ``motion_status`` missed).
        """
        from rclpy.qos import QoSProfile, ReliabilityPolicy

        received = []
        callback = received.append if transform is None else (lambda msg: received.append(transform(msg)))
        policy = ReliabilityPolicy.RELIABLE if reliable else ReliabilityPolicy.BEST_EFFORT
        subscription = self.node.create_subscription(msg_type, topic, callback,
                                                     QoSProfile(depth=depth, reliability=policy))
        if matched:
            wait_until(lambda: subscription.get_publisher_count() > 0, timeout,
                       what=f"a publisher matched on {topic}")
        return received

    def publisher(self, msg_type, topic):
        """The (cached) reliable publisher (depth 10) on ``topic``."""
        from rclpy.qos import QoSProfile, ReliabilityPolicy

        key = (msg_type, topic)
        if key not in self._publishers:
            self._publishers[key] = self.node.create_publisher(
                msg_type, topic, QoSProfile(depth=10, reliability=ReliabilityPolicy.RELIABLE))
        return self._publishers[key]

    def close(self):
        """End the spin thread, then the executor and the node."""
        self._stop.set()
        self._thread.join(timeout=5.0)
        self.executor.shutdown(timeout_sec=2.0)
        self.node.destroy_node()


def wait_until(predicate, timeout, interval=0.01, what="condition"):
    """Poll ``predicate`` until true; raise TimeoutError naming ``what`` after ``timeout`` wall seconds.

    A budget for things to happen on a loaded machine, never a measure of correctness.
    """
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        if predicate():
            return
        time.sleep(interval)
    raise TimeoutError(f"timed out after {timeout} s waiting for {what}")


def stamp_ns(msg):
    """Stamp of a message (its header's, or its own ``stamp`` field) in integer nanoseconds."""
    stamp = msg.header.stamp if hasattr(msg, "header") else msg.stamp
    return stamp.sec * 1_000_000_000 + stamp.nanosec


def stamp_s(msg):
    """Stamp of a message (its header's, or its own ``stamp`` field) in seconds."""
    return stamp_ns(msg) * 1e-9


def diagnostic_values(array, name_prefix="/dexter/dexter_driver:"):
    """``key -> value`` of the first status of a DiagnosticArray whose name starts with ``name_prefix``, or None."""
    for status in array.status:
        if status.name.startswith(name_prefix):
            return {kv.key: kv.value for kv in status.values}
    return None


def newest_diagnostic_values(arrays, name_prefix="/dexter/dexter_driver:", start=0):
    """:func:`diagnostic_values` of the newest of ``arrays[start:]`` (DiagnosticArrays as received, a list
    being filled) that has a status named ``name_prefix...``, or None."""
    for array in reversed(list(arrays)[start:]):
        values = diagnostic_values(array, name_prefix)
        if values is not None:
            return values
    return None


def drop_counts(values, topic=""):
    """``{"dropped <topic> <reason>": count}`` among diagnostic ``values`` (only ``topic``'s, when given)."""
    prefix = f"dropped {topic}" if topic else "dropped "
    return {k: int(v) for k, v in values.items() if k.startswith(prefix)}
