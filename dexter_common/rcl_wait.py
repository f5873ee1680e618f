"""Waiting on and taking from rclpy entities without an executor: the one home of rclpy's private API.

The driver's servo loop and its read-server process handle one subscription
or two services themselves, for latency: no executor hand-over between
threads. rclpy has no public API for that, so its private layer
(``rclpy_implementation.WaitSet``, ``take_message``, ``service_take_request``)
is used here and only here; a change of rclpy breaks this module alone.
"""

from rclpy.impl.implementation_singleton import rclpy_implementation


def take_message(subscription):
    """The next message of ``subscription``, or None when none is waiting."""
    with subscription.handle:
        taken = subscription.handle.take_message(subscription.msg_type, subscription.raw)
    return None if taken is None else taken[0]


def take_request(service):
    """``(request, header)`` of the next request of ``service``, or None when none is waiting."""
    with service.handle:
        taken = service.handle.service_take_request(service.srv_type.Request)
    if taken is None or taken[1] is None:
        return None
    return taken


class EntityWaitSet:
    """A wait set of a fixed list of subscriptions and services, built once.

    Parameters
    ----------
    context : rclpy.context.Context
        Context of the entities.
    subscriptions, services : sequence
        rclpy subscriptions and services to wait on.
    """

    def __init__(self, context, subscriptions=(), services=()):
        self.context = context
        self.subscriptions = list(subscriptions)
        self.services = list(services)
        self._wait_set = rclpy_implementation.WaitSet(len(self.subscriptions), 0, 0, 0, len(self.services), 0,
                                                      context.handle)

    def wait(self, timeout_ns):
        """Block (GIL released) until an entity is ready or ``timeout_ns`` pass; returns the ready entities."""
        wait_set = self._wait_set
        handles = [s.handle for s in self.subscriptions] + [s.handle for s in self.services]
        for handle in handles:
            handle.__enter__()
        try:
            with self.context.handle:
                wait_set.clear_entities()
                for s in self.subscriptions:
                    wait_set.add_subscription(s.handle)
                for s in self.services:
                    wait_set.add_service(s.handle)
                wait_set.wait(int(timeout_ns))
        finally:
            for handle in reversed(handles):
                handle.__exit__(None, None, None)
        ready = set(wait_set.get_ready_entities("subscription")) | set(wait_set.get_ready_entities("service"))
        return [e for e in self.subscriptions + self.services if e.handle.pointer in ready]
