"""The lockstep's transport floor: two bare processes exchange a state and its command, and do nothing else.

One process stands for the driver (``ping``): it publishes an 8-joint
``sensor_msgs/JointState`` and waits for the ``dexter_interfaces/JointCommand``
answering it (same stamp), then publishes the next state, as the driver's
lockstep does. The other stands for the controller (``echo``): it waits for a
state and answers it at once with a command of the controller's size (the
configured ``controller.horizon_samples`` samples of 8 joints:
``sample_times``, ``position``, ``velocity``, ``effort``). The QoS are the
suite's: joint_states published at ``STREAM_DEPTH`` and taken at depth 1 (the
controller's subscription), joint_command at ``RELIABLE`` on both ends.

Two paths, both ends alike:

- ``raw``: wait sets without an executor (:mod:`dexter_common.rcl_wait`),
  serialised bytes published and taken (the state packed as
  :mod:`dexter_driver.servo.raw_states` does, the command a serialised template
  whose stamp is overwritten): the fastest exchange rclpy allows;
- ``executor``: ``spin_once`` of a single-threaded executor, messages
  deserialised into objects and published as objects.

Run by ``bench/bench_suite_rtf.py``:
``python -m dexter_testing.transport_floor echo --path raw`` in one process,
``python -m dexter_testing.transport_floor ping --path raw --rounds N`` in the
other; ``ping`` prints its figures as one JSON line prefixed ``FLOOR``, then
sends a state with a negative stamp, after which ``echo`` prints its own
(``ECHO``) and exits.
"""

import argparse
import array
import json
import statistics
import struct
import subprocess
import sys
import time

#: Namespace of the floor's topics (apart from the suite's, should both run in one domain).
NAMESPACE = "/dexter_floor"
#: The stamp offset in a serialised JointState / JointCommand: the first field, after the 4-byte CDR header.
STAMP_OFFSET = 4
STAMP = struct.Struct("<iI")
#: Sim time between two states, ns (the suite's 250 Hz state rate).
STATE_PERIOD_NS = 4_000_000
#: Wall seconds a round may take before its state counts as lost (and the next one is sent), by default.
ROUND_TIMEOUT_S = 1.0
#: Printed before the JSON figures of each end.
PING_TAG, ECHO_TAG = "FLOOR", "ECHO"


def raw_stamp_ns(data):
    """Stamp (integer ns) of a serialised JointState or JointCommand."""
    sec, nanosec = STAMP.unpack_from(data, STAMP_OFFSET)
    return sec * 1_000_000_000 + nanosec


def answer(template, state):
    """The serialised command answering the serialised ``state``: ``template`` (a bytearray of a serialised
    JointCommand, changed in place) with the state's stamp."""
    template[STAMP_OFFSET:STAMP_OFFSET + STAMP.size] = state[STAMP_OFFSET:STAMP_OFFSET + STAMP.size]
    return bytes(template)


def command_sizes():
    """``(joint names, horizon samples)`` of the suite's configuration: the size of the controller's command."""
    from dexter_model import RobotModel

    model = RobotModel.from_yaml("dexter")
    return list(model.joint_names), int(model.config["controller"]["horizon_samples"])


def command_message(names, horizon, sec=0, nanosec=0):
    """A ``JointCommand`` of the controller's size (a tracking command), stamped ``sec`` s + ``nanosec`` ns."""
    from dexter_interfaces.msg import JointCommand

    msg = JointCommand(mode=JointCommand.MODE_TRACK, motion_id=1)
    msg.stamp.sec, msg.stamp.nanosec = sec, nanosec
    n = horizon * len(names)
    msg.sample_times = array.array("d", [k * STATE_PERIOD_NS * 1e-9 for k in range(horizon)])
    msg.position, msg.velocity, msg.effort = (array.array("d", [0.1 * i] * n) for i in (1, 2, 3))
    return msg


def _endpoints(path, publish_type, publish_topic, publish_qos, take_type, take_topic, take_qos, callback=None):
    """rclpy (initialised), a node, its publisher and subscription, and the context's wait set or executor."""
    import rclpy
    from rclpy.executors import SingleThreadedExecutor

    from dexter_common.rcl_wait import EntityWaitSet

    rclpy.init()
    node = rclpy.create_node(f"floor_{publish_topic}", namespace=NAMESPACE, start_parameter_services=False)
    publisher = node.create_publisher(publish_type, publish_topic, publish_qos)
    raw = path == "raw"
    subscription = node.create_subscription(take_type, take_topic, callback or (lambda msg: None), take_qos, raw=raw)
    if raw:
        return node, publisher, subscription, EntityWaitSet(node.context, subscriptions=[subscription])
    executor = SingleThreadedExecutor()
    executor.add_node(node)
    return node, publisher, subscription, executor


def _wait_matched(publisher, subscription, timeout_s=30.0):
    deadline = time.monotonic() + timeout_s
    while publisher.get_subscription_count() < 1 or subscription.get_publisher_count() < 1:
        if time.monotonic() > deadline:
            raise TimeoutError("the other floor process did not match within 30 s")
        time.sleep(0.01)


def _stats_us(values_ns):
    """Median, p90, p99 and mean of ``values_ns``, in us."""
    if not values_ns:
        return {key: float("nan") for key in ("median", "p90", "p99", "mean")}
    ordered = sorted(values_ns)

    def at(q):
        return ordered[min(len(ordered) - 1, int(q * len(ordered)))] * 1e-3

    return {"median": statistics.median(ordered) * 1e-3, "p90": at(0.9), "p99": at(0.99),
            "mean": statistics.fmean(ordered) * 1e-3}


def ping(path, rounds, warm_up, round_timeout_s=ROUND_TIMEOUT_S):
    """The driver's end: ``warm_up + rounds`` states out, each answer waited for up to ``round_timeout_s`` wall
    seconds (else counted lost); prints the figures."""
    from rclpy.duration import Duration
    from sensor_msgs.msg import JointState

    from dexter_common import topics
    from dexter_common.rcl_wait import take_message
    from dexter_driver.servo.raw_states import JointStateBytes
    from dexter_interfaces.msg import JointCommand

    names, _ = command_sizes()
    answered = []  # the executor path's callback: stamps of the commands received
    node, publisher, subscription, waiter = _endpoints(
        path, JointState, topics.JOINT_STATES, topics.STREAM_DEPTH, JointCommand, topics.JOINT_COMMAND,
        topics.RELIABLE, callback=lambda msg: answered.append(msg.stamp.sec * 1_000_000_000 + msg.stamp.nanosec))
    _wait_matched(publisher, subscription)
    values = [0.25] * len(names)
    packer = JointStateBytes(names)
    state = JointState(name=names, position=values, velocity=values, effort=values)
    round_trips, lost = [], 0
    cpu0 = None
    for k in range(1, warm_up + rounds + 2):
        if k == warm_up + 1:
            cpu0, round_trips, lost = time.process_time(), [], 0
        last = k == warm_up + rounds + 1
        sec, nanosec = (-1, 0) if last else divmod(k * STATE_PERIOD_NS, 1_000_000_000)
        started = time.perf_counter_ns()
        if path == "raw":
            publisher.publish(packer.pack(sec, nanosec, values, values, values))
        else:
            state.header.stamp.sec, state.header.stamp.nanosec = sec, nanosec
            publisher.publish(state)
        if last:  # the echo's cue to stop: delivered before this process and its writer go away
            publisher.wait_for_all_acked(Duration(seconds=10.0 * round_timeout_s))
            break
        wanted, deadline = k * STATE_PERIOD_NS, time.monotonic() + round_timeout_s
        while time.monotonic() < deadline:
            if path == "raw":
                waiter.wait(round_timeout_s * 1e9)
                taken = take_message(subscription)
                if taken is not None and raw_stamp_ns(taken) == wanted:
                    break
            else:
                waiter.spin_once(timeout_sec=round_timeout_s)
                if answered and answered[-1] == wanted:
                    break
        else:
            lost += 1
            continue
        round_trips.append(time.perf_counter_ns() - started)
    cpu_s = time.process_time() - cpu0
    print(PING_TAG, json.dumps({"path": path, "rounds": len(round_trips), "lost": lost,
                                "round_trip_us": _stats_us(round_trips),
                                "cpu_us_per_round": 1e6 * cpu_s / max(1, rounds)}), flush=True)
    node.destroy_node()


def echo(path):
    """The controller's end: every state answered at once with a command of the controller's size, until a
    state with a negative stamp; prints its time from taking a state to having published the command."""
    from rclpy.serialization import serialize_message
    from sensor_msgs.msg import JointState

    from dexter_common import topics
    from dexter_common.rcl_wait import take_message
    from dexter_interfaces.msg import JointCommand

    names, horizon = command_sizes()
    template = bytearray(serialize_message(command_message(names, horizon)))
    command = command_message(names, horizon)
    turnarounds, done = [], []

    def on_state(msg):  # the executor path: a deserialised state answered by a message object
        started = time.perf_counter_ns()
        if msg.header.stamp.sec < 0:
            done.append(True)
            return
        command.stamp = msg.header.stamp
        publisher.publish(command)
        turnarounds.append(time.perf_counter_ns() - started)

    node, publisher, subscription, waiter = _endpoints(
        path, JointCommand, topics.JOINT_COMMAND, topics.RELIABLE, JointState, topics.JOINT_STATES, 1,
        callback=on_state)
    cpu0 = time.process_time()
    while not done:
        if path != "raw":
            waiter.spin_once(timeout_sec=0.1)
            continue
        waiter.wait(100_000_000)
        started = time.perf_counter_ns()
        taken = take_message(subscription)
        if taken is None:
            continue
        if raw_stamp_ns(taken) < 0:
            break
        publisher.publish(answer(template, taken))
        turnarounds.append(time.perf_counter_ns() - started)
    cpu_s = time.process_time() - cpu0
    print(ECHO_TAG, json.dumps({"path": path, "answered": len(turnarounds),
                                "command_bytes": len(template), "turnaround_us": _stats_us(turnarounds),
                                "cpu_us_per_answer": 1e6 * cpu_s / max(1, len(turnarounds))}), flush=True)
    node.destroy_node()


def tagged(output, tag):
    """The figures an end printed (the JSON after ``tag``) in ``output``, or None."""
    for line in reversed(output.splitlines()):
        if line.startswith(tag + " "):
            return json.loads(line[len(tag) + 1:])
    return None


def measure(path, rounds, warm_up=200, timeout_s=120.0, round_timeout_s=ROUND_TIMEOUT_S):
    """Run both ends as processes of this interpreter (the caller's environment: domain, discovery range)
    on ``path`` (``timeout_s``: wall s for the whole exchange; ``round_timeout_s``: for one round, see
    :func:`ping`); returns ``(ping figures, echo figures)`` as they printed them.

    Raises
    ------
    RuntimeError
        An end did not print its figures (with its output).
    """
    from .processes import ChildProcess

    module = [sys.executable, "-m", __name__]
    echo_end = ChildProcess(module + ["echo", "--path", path], f"floor-echo-{path}")
    ping_end = ChildProcess(module + ["ping", "--path", path, "--rounds", rounds, "--warm-up", warm_up,
                                      "--round-timeout", round_timeout_s],
                            f"floor-ping-{path}")
    try:
        ping_end.process.wait(timeout_s)
        echo_end.process.wait(10.0)
    except subprocess.TimeoutExpired:
        pass  # a hung end: stopped below, its output says why
    finally:
        ping_end.stop()
        echo_end.stop()
    figures = tagged(ping_end.output(), PING_TAG), tagged(echo_end.output(), ECHO_TAG)
    if None in figures:
        raise RuntimeError(f"the {path} floor did not finish:\n{ping_end.output()[-2000:]}\n"
                           f"{echo_end.output()[-2000:]}")
    return figures


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("role", choices=("ping", "echo"))
    parser.add_argument("--path", choices=("raw", "executor"), default="raw")
    parser.add_argument("--rounds", type=int, default=2000, help="measured round trips (ping)")
    parser.add_argument("--warm-up", type=int, default=200, help="round trips left out first (ping)")
    parser.add_argument("--round-timeout", type=float, default=ROUND_TIMEOUT_S,
                        help="wall s before a round counts as lost (ping)")
    args = parser.parse_args(argv)
    if args.role == "ping":
        ping(args.path, args.rounds, args.warm_up, args.round_timeout)
    else:
        echo(args.path)
    return 0


if __name__ == "__main__":
    sys.exit(main())
