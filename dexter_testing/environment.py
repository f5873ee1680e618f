"""Process environment of tests and benchmarks: DDS on loopback only, a domain of their own.

:func:`isolate` must run before anything creates an rclpy context: the middleware reads
``ROS_DOMAIN_ID`` and ``ROS_AUTOMATIC_DISCOVERY_RANGE`` then. Every process started
afterwards from :mod:`dexter_testing.processes` inherits ``os.environ``.
"""

import os
import random
import sys
import time

DISCOVERY_RANGE = "ROS_AUTOMATIC_DISCOVERY_RANGE"
DOMAIN = "ROS_DOMAIN_ID"
#: Domains of test sessions (picked at random, not probed: a probe costs seconds).
TEST_DOMAINS = range(1, 60)
#: Domains of benchmarks (probed: the first one in which no node is seen), apart from the tests'.
BENCH_DOMAINS = range(60, 81)
#: Variables that could send DDS traffic off loopback (peers, XML profiles) or override the range.
UNSAFE_VARIABLES = ("ROS_STATIC_PEERS", "FASTRTPS_DEFAULT_PROFILES_FILE", "FASTDDS_DEFAULT_PROFILES_FILE",
                    "RMW_FASTRTPS_USE_QOS_FROM_XML", "ROS_LOCALHOST_ONLY", "CYCLONEDDS_URI")


def isolate(domains=TEST_DOMAINS, domain=None, probe=False, settle_s=3.5):
    """Loopback-only discovery and a private domain id, set in ``os.environ``; returns the id.

    Parameters
    ----------
    domains : range
        Where to pick the domain from.
    domain : int, optional
        Use this domain (it must lie in ``domains``); with ``probe``, warn when it is in use.
    probe : bool
        Take the first domain (in random order) in which no node is seen within ``settle_s``
        seconds of wall time (other sessions on this machine pick domains at random too);
        if every one is in use, the least crowded.
    settle_s : float
        How long a probe listens, s (a new participant sees the others after 2-3 s).

    Returns
    -------
    int
        The domain id now in ``os.environ["ROS_DOMAIN_ID"]``.
    """
    for key in UNSAFE_VARIABLES:
        os.environ.pop(key, None)
    os.environ[DISCOVERY_RANGE] = "LOCALHOST"
    if domain is not None and int(domain) not in domains:
        raise ValueError(f"ROS_DOMAIN_ID {domain} is outside the private range {domains.start}-{domains.stop - 1}")
    candidates = [int(domain)] if domain is not None else random.SystemRandom().sample(list(domains), len(domains))
    chosen = candidates[0]
    if probe:
        busy = {}
        for candidate in candidates:
            others = nodes_in_domain(candidate, settle_s)
            if not others:
                chosen = candidate
                break
            busy[candidate] = others
        else:
            chosen = min(busy, key=lambda d: len(busy[d]))
            print(f"WARNING: ROS_DOMAIN_ID {chosen} is in use by {busy[chosen]}", file=sys.stderr)
    os.environ[DOMAIN] = str(chosen)
    return chosen


def nodes_in_domain(domain, settle_s=3.5):
    """Names of the nodes seen in ``domain`` within ``settle_s`` wall seconds (a throw-away context)."""
    import rclpy
    from rclpy.context import Context

    context = Context()
    rclpy.init(context=context, domain_id=int(domain))
    try:
        node = rclpy.create_node("dexter_domain_probe", context=context, start_parameter_services=False)
        try:
            deadline = time.monotonic() + settle_s
            while True:
                others = other_nodes(node)
                if others or time.monotonic() > deadline:
                    return others
                time.sleep(0.1)
        finally:
            node.destroy_node()
    finally:
        context.try_shutdown()


def other_nodes(node, settle_s=0.0):
    """Fully qualified names of the nodes ``node`` sees (after ``settle_s`` wall seconds), itself left out."""
    if settle_s > 0.0:
        time.sleep(settle_s)
    return [f"{ns.rstrip('/')}/{name}" for name, ns in node.get_node_names_and_namespaces()
            if name != node.get_name()]
