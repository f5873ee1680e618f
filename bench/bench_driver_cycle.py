"""CPU cost of one driver control cycle: physics + PID + amortised state publishing.

Four measurements, all in this process:

1. ``DriverCore.step()`` alone (PyBullet step, encoders, reference, PID),
   timed per call: CPU time of this thread (``time.thread_time_ns``) and
   wall time (``time.perf_counter_ns``); median, p99, mean. A breakdown times
   the parts of a step on their own (same calls, separate loops).
2. ``ServoLoop.publish_state``, which the node runs once every
   ``control_rate_hz / state_rate_hz`` steps, timed per call after the node's
   loop thread has been stopped: JointState + Clock (nobody subscribes to the
   optional streams, the suite's case), and as if someone listened to them all
   (+ ee_pose and ground truth, two fused-kernel FKs); and the /tf publication
   (``TfPublisher.publish``) added every ``state_rate_hz / tf_rate_hz`` calls
   while /tf is listened to.
3. The real ``DriverNode`` (rclpy in-process, executor spun in a background
   thread, ``mode:=fast fast_idle_rtf:=-1`` = unpaced): its own counters
   ``loop_cpu_s`` (CPU of the loop thread without the waits) and
   ``core.steps`` are read every wall second; the figure is
   ``d loop_cpu_s / d steps`` per 1-s window, median over the windows
   (target <= 50 us per cycle at 1 kHz). Once more at 1 kHz with a node of this
   process subscribed to every optional stream.
4. The same node in ``mode:=realtime`` (the default) at 1000 Hz, paced to the
   wall clock: the same counters (the loop's CPU then includes the system
   calls of its pacing sleeps).

1-3 are measured at control_rate_hz 1000 and 3000 (state published at 250 Hz of sim time), each for
both transmissions: ``cable`` (the default: motor encoders decoupled through C^-1, the transmission
model between the PID and the links, the ground-truth topics) and ``rigid``. Targets at 1 kHz: cable
<= 60 us, rigid <= 50 us per cycle.

Usage::

    .venv/bin/python bench/bench_driver_cycle.py [--quick] [--steps 20000] [--windows 8]
"""

from __future__ import annotations

import argparse
import sys
import threading
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))

import numpy as np  # noqa: E402
from _report import machine_line, pct, table  # noqa: E402

from dexter_testing.environment import BENCH_DOMAINS, isolate, other_nodes  # noqa: E402

TARGET_US = {"cable": 60.0, "rigid": 50.0}
TRANSMISSIONS = ("cable", "rigid")


def stats_us(ns):
    a = np.asarray(ns, dtype=float) / 1e3
    return float(np.median(a)), pct(a, 99), float(a.mean())


def time_calls(fn, count):
    """Per-call thread-CPU and wall ns of ``fn()``."""
    cpu = np.empty(count)
    wall = np.empty(count)
    tcpu, twall = time.thread_time_ns, time.perf_counter_ns
    for i in range(count):
        c0, w0 = tcpu(), twall()
        fn()
        w1, c1 = twall(), tcpu()
        cpu[i], wall[i] = c1 - c0, w1 - w0
    return cpu, wall


def bench_core(model, rate, steps, part_calls, transmission):
    """``core.step()`` per call, then the parts of one step, each timed in its own loop (thread CPU, median us).

    Returns (cpu ns, wall ns, {part: median us}).
    """
    from dexter_driver.hardware.core import DriverCore

    core = DriverCore(model, control_rate_hz=rate, transmission=transmission)
    try:
        for _ in range(500):
            core.step()
        cpu, wall = time_calls(core.step, steps)
        q, qd = core.sim.link_state()
        qm, qdm = core.encoders.read(q)
        torque = core.pid.update(core._hold, core._zeros, qm, qdm, core._zeros)
        parts = {
            "sim.link_state() (getJointStates)": lambda: core.sim.link_state(),
            "encoders.read()": lambda: core.encoders.read(q),
            "pid.update()": lambda: core.pid.update(core._hold, core._zeros, qm, qdm, core._zeros),
            "sim.step() (set torques + stepSimulation)": lambda: core.sim.step(torque),
        }
        if core.drive is not None:
            drive = core.drive
            parts["decoupling C^-1 (position + velocity)"] = lambda: (drive.coupling.solve(qm),
                                                                      drive.coupling.solve(qdm))
            parts["transmission step (motors, cables, friction)"] = lambda: drive.step(core._zeros, q, qd)
        breakdown = {name: float(np.median(time_calls(fn, part_calls)[0])) / 1e3 for name, fn in parts.items()}
    finally:
        core.close()
    return cpu, wall, breakdown


def label(key):
    """``cable 1000 Hz`` for the key (transmission, rate)."""
    return f"{key[0]} {key[1]:.0f} Hz"


def listen_to_everything(node):
    """A second node in this process subscribing to every optional stream of the driver (never spun:
    the messages are delivered and queued, which is what the publisher pays for)."""
    from geometry_msgs.msg import PoseStamped
    from sensor_msgs.msg import JointState
    from tf2_msgs.msg import TFMessage

    import rclpy
    from dexter_common import topics

    listener = rclpy.create_node("bench_listener", namespace=node.get_namespace(), context=node.context)
    for msg_type, topic in ((PoseStamped, topics.EE_POSE), (JointState, topics.GROUND_TRUTH_JOINT_STATES),
                            (PoseStamped, topics.GROUND_TRUTH_EE_POSE), (TFMessage, topics.TF)):
        listener.create_subscription(msg_type, topic, lambda _: None, topics.TF_QOS if topic == topics.TF else 10)
    return listener


def bench_node(rate, windows, publish_calls, mode="fast", transmission="cable", listeners=False):
    """Run the real DriverNode (fast: unpaced; realtime: paced to the wall clock); per-window us/cycle from
    its counters, then time ServoLoop.publish_state. ``listeners``: someone subscribes to every optional
    stream (ee_pose, ground truth, /tf), which the driver then publishes too."""
    import rclpy
    from rclpy.executors import SingleThreadedExecutor

    from dexter_driver.node import DriverNode

    rclpy.init(args=["--ros-args", "--log-level", "warn", "-p", f"mode:={mode}", "-p", "fast_idle_rtf:=-1.0",
                     "-p", f"control_rate_hz:={rate:.1f}", "-p", f"transmission:={transmission}"])
    node = executor = spinner = listener = None
    result = {}
    try:
        node = DriverNode()
        if listeners:
            listener = listen_to_everything(node)
        executor = SingleThreadedExecutor()
        executor.add_node(node)
        spinner = threading.Thread(target=executor.spin, name="bench-node-executor", daemon=True)
        spinner.start()
        # The driver's own helper nodes (servo, read server) are not foreign. Also the warm-up of the loop.
        others = [name for name in other_nodes(node, settle_s=1.0)
                  if not name.startswith("/dexter/dexter_driver") and name != "/dexter/bench_listener"]
        samples = []
        for _ in range(windows + 1):
            samples.append((time.perf_counter(), node.core.steps, node.loop.cpu_s, time.process_time()))
            time.sleep(1.0)
        rows = []
        for (w0, s0, c0, p0), (w1, s1, c1, p1) in zip(samples, samples[1:]):
            steps = s1 - s0
            rows.append({
                "us_per_cycle": 1e6 * (c1 - c0) / max(steps, 1),
                "steps_per_s": steps / (w1 - w0),
                "process_cpu_us_per_cycle": 1e6 * (p1 - p0) / max(steps, 1),
            })
        result["windows"] = rows
        result["foreign"] = others
        result["decimation"] = node.loop.decimation
        result["loop_thread_alive"] = node.loop.alive
        result["streams"] = node.loop.optional_streams()
        # Stop the loop thread, then time the state publication alone from this thread.
        node.loop.halt(timeout=5.0)
        m = node.core.measurement()
        fk = node.loop.kinematics.fk
        for _ in range(200):
            node.loop.publish_state(m)
        result["publish"] = time_calls(lambda: node.loop.publish_state(m), publish_calls)
        looked_up = node.loop._listeners
        node.loop._listeners = lambda: {key: True for key in looked_up()}  # as if everything were listened to
        node.loop._listened = node.loop._listeners()
        result["publish_all"] = time_calls(lambda: node.loop.publish_state(m), publish_calls)
        del node.loop._listeners
        result["fk"] = time_calls(lambda: fk(m.values[0]), publish_calls)
        stamp = node.loop._stamp
        result["tf"] = time_calls(lambda: node.tf.publish(stamp, m.values[0]), publish_calls)
        result["tf_every"] = node.loop.decimation * node.tf.every
    finally:
        if executor is not None:
            executor.shutdown(timeout_sec=2.0)
        if spinner is not None:
            spinner.join(timeout=2.0)
        if listener is not None:
            listener.destroy_node()
        if node is not None:
            node.close()
            node.destroy_node()
        rclpy.try_shutdown()
    return result


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--quick", action="store_true", help="shorter run (5,000 steps, 3 windows)")
    parser.add_argument("--steps", type=int, default=None, help="timed core.step() calls per rate (20000)")
    parser.add_argument("--windows", type=int, default=None, help="1-s windows of the node run per rate (8)")
    parser.add_argument("--domain", type=int, default=None, help="ROS_DOMAIN_ID (60-80; default: a free one)")
    args = parser.parse_args()
    steps = args.steps or (5000 if args.quick else 20000)
    windows = args.windows or (3 if args.quick else 8)
    publish_calls = 2000 if args.quick else 5000
    domain = isolate(BENCH_DOMAINS, domain=args.domain, probe=True)
    sys.setswitchinterval(0.0001)  # as dexter_driver's main(): the loop shares the GIL with the executor

    from dexter_model import RobotModel

    model = RobotModel.from_yaml("dexter")
    print("bench_driver_cycle: CPU per driver control cycle")
    print(machine_line())
    print(f"ROS_DOMAIN_ID {domain}, discovery LOCALHOST; {steps} core steps, {windows} x 1 s node windows per rate\n")

    rates = [(t, r) for t in TRANSMISSIONS for r in (1000.0, 3000.0)]
    core_res, breakdown, node_res = {}, {}, {}
    for key in rates:
        cpu, wall, breakdown[key] = bench_core(model, key[1], steps, max(2000, steps // 10), key[0])
        core_res[key] = (cpu, wall)
    for key in rates:
        node_res[key] = bench_node(key[1], windows, publish_calls, transmission=key[0])
    listened = {t: bench_node(1000.0, windows, publish_calls, transmission=t, listeners=True) for t in TRANSMISSIONS}
    realtime = bench_node(1000.0, windows, publish_calls, mode="realtime")

    print("1. DriverCore.step() alone (physics + encoders + reference + PID), per call")
    rows = []
    for rate in rates:
        cpu, wall = core_res[rate]
        c, w = stats_us(cpu), stats_us(wall)
        rows.append([label(rate), f"{c[0]:.1f}", f"{c[1]:.1f}", f"{c[2]:.1f}", f"{w[0]:.1f}", f"{w[1]:.1f}",
                     f"{w[2]:.1f}"])
    print(table(["rate", "CPU p50 us", "CPU p99 us", "CPU mean us", "wall p50 us", "wall p99 us",
                      "wall mean us"], rows))
    print("\n   breakdown (each part timed in its own loop, thread CPU median us)")
    names = list(breakdown[rates[0]])
    rows = [[n] + [f"{breakdown[r][n]:.1f}" if n in breakdown[r] else "-" for r in rates] for n in names]
    rows.append(["sum of parts"] + [f"{sum(breakdown[r].values()):.1f}" for r in rates])
    print(table(["part"] + [label(r) for r in rates], rows))

    print("\n2. ServoLoop.publish_state per call: joint_states + /clock (nobody listens to the optional streams),"
          " and with ee_pose + ground truth (2 model.fk) as if listened to")
    rows = []
    for rate in rates:
        res = node_res[rate]
        c, w = stats_us(res["publish"][0]), stats_us(res["publish"][1])
        everything = stats_us(res["publish_all"][0])
        fk = stats_us(res["fk"][0])
        dec = res["decimation"]
        rows.append([label(rate), f"1/{dec}", f"{c[0]:.1f}", f"{c[1]:.1f}", f"{w[0]:.1f}", f"{c[0] / dec:.1f}",
                     f"{everything[0]:.1f}", f"{fk[0]:.1f}", f"{everything[0] / dec:.1f}"])
    print(table(["rate", "every", "CPU p50 us", "CPU p99 us", "wall p50 us", "amortised us/cycle",
                 "listened: CPU p50 us", "fk p50 us", "listened: amortised us/cycle"], rows))
    print("   (publish_state also publishes /tf every few calls; its per-call figures are the p50 of the calls"
          " without it)")
    print("\n   TfPublisher.publish (8 link transforms from the measured state, TFMessage), no subscriber, per call")
    rows = []
    for rate in rates:
        res = node_res[rate]
        c = stats_us(res["tf"][0])
        rows.append([label(rate), f"1/{res['tf_every']}", f"{c[0]:.1f}", f"{c[1]:.1f}",
                     f"{c[0] / res['tf_every']:.2f}"])
    print(table(["rate", "every", "CPU p50 us", "CPU p99 us", "amortised us/cycle"], rows))

    print("\n3. Real DriverNode, mode fast, fast_idle_rtf -1 (unpaced): loop.cpu_s / core.steps per 1-s window")
    rows = []
    summary = []
    for rate in rates:
        res = node_res[rate]
        us = [w["us_per_cycle"] for w in res["windows"]]
        sps = [w["steps_per_s"] for w in res["windows"]]
        proc = [w["process_cpu_us_per_cycle"] for w in res["windows"]]
        med = float(np.median(us))
        core_p50 = stats_us(core_res[rate][0])[0]
        pub_amortised = stats_us(res["publish"][0])[0] / res["decimation"]
        rows.append([label(rate), len(us), f"{med:.1f}", f"{min(us):.1f}", f"{max(us):.1f}",
                     f"{np.median(sps):.0f}", f"{np.median(sps) / rate[1]:.2f}", f"{np.median(proc):.1f}",
                     f"{core_p50 + pub_amortised:.1f}"])
        summary.append((rate, med))
        if res["foreign"]:
            print(f"   note: other nodes seen in domain {domain}: {res['foreign']}")
    for t in TRANSMISSIONS:
        res = listened[t]
        us = [w["us_per_cycle"] for w in res["windows"]]
        sps = [w["steps_per_s"] for w in res["windows"]]
        proc = [w["process_cpu_us_per_cycle"] for w in res["windows"]]
        rows.append([f"{t} 1000 Hz, all streams listened", len(us), f"{np.median(us):.1f}", f"{min(us):.1f}",
                     f"{max(us):.1f}", f"{np.median(sps):.0f}", f"{np.median(sps) / 1000.0:.2f}",
                     f"{np.median(proc):.1f}", "-"])
    print(table(["rate", "windows", "us/cycle median", "min", "max", "steps/s", "RTF",
                      "process CPU us/cycle", "core p50 + publish/N"], rows))
    print("   (the driver publishes ee_pose, the ground truth and /tf only while someone subscribes; the suite's own"
          " nodes do not, so the first rows are its normal case)")
    print("   optional streams published, all listened: " + "; ".join(
        f"{t}: {', '.join(listened[t]['streams']) or 'none'}" for t in TRANSMISSIONS))
    print("   (us/cycle = CPU of the loop thread per step incl. amortised publishing; process CPU includes the"
          " executor thread and DDS threads)")
    print("   per-window us/cycle:")
    for rate in rates:
        print(f"     {label(rate)}: " + ", ".join(f"{w['us_per_cycle']:.1f}" for w in node_res[rate]["windows"]))

    us = [w["us_per_cycle"] for w in realtime["windows"]]
    sps = [w["steps_per_s"] for w in realtime["windows"]]
    proc = [w["process_cpu_us_per_cycle"] for w in realtime["windows"]]
    print("\n4. Real DriverNode, mode realtime (the default), 1000 Hz paced to the wall clock: same counters")
    print(table(["rate", "windows", "us/cycle median", "min", "max", "steps/s", "process CPU us/cycle"],
                [["1000 Hz", len(us), f"{np.median(us):.1f}", f"{min(us):.1f}", f"{max(us):.1f}",
                  f"{np.median(sps):.0f}", f"{np.median(proc):.1f}"]]))
    print("   (the loop thread's CPU includes the pacing sleeps' system calls; process CPU also counts the executor,"
          " DDS threads and the idle executor's timers)")
    summary.append(("1000 Hz realtime", float(np.median(us))))

    print("\nComparison against the targets (1 kHz, median window: cable <= 60 us, rigid <= 50 us per cycle):")
    for rate, med in summary:
        if isinstance(rate, str):
            print(f"  {rate}: {med:.1f} us/cycle  (info: adds the pacing sleep and the cold caches after it, which"
                  " are not physics, PID or publishing)")
            continue
        target = TARGET_US[rate[0]]
        verdict = (f"PASS (<= {target:.0f})" if med <= target else f"FAIL (> {target:.0f})") \
            if rate[1] == 1000.0 else "(info)"
        print(f"  {label(rate)}: {med:.1f} us/cycle  {verdict}   "
              f"= {100 * med * rate[1] / 1e6:.1f} % of one core at real time")
    return 0


if __name__ == "__main__":
    sys.exit(main())
