"""Real-time factor of the whole suite through ROS in fast mode (lockstep driver <-> controller).

Starts ``dexter_driver --ros-args -p mode:=fast``, ``dexter_planner`` and
``dexter_controller`` from ``.venv/bin`` as subprocesses, with
``ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST`` (forced: DDS never leaves
loopback; ``ROS_STATIC_PEERS`` and DDS profile variables are removed from the
environment) and a private ``ROS_DOMAIN_ID`` from 71-80 (the first one, in
random order, on which no ROS node is seen; ``--domain`` to force one).
A client node spinning in a background thread then calls
``/dexter/move_arm_q`` (``wait: true``) for a few moves and measures, per
move:

- sim time elapsed during the motion: the span of the ``/dexter/joint_states``
  header stamps (sim time in fast mode) received during the call, from the
  motion's start state to its terminal status (the driver pauses the
  simulation while the planner works; after the terminal status the idle
  driver runs on at ``fast_idle_rtf`` until the answer is delivered, which
  is left out of the sim time but stays in the wall time);
- the same from the ``motion_status`` stamps (ACCEPTED -> terminal), as a
  cross-check (``--no-observer``: the only source, no joint_states
  subscription, to see what observing costs);
- wall time of the service call;
- real-time factor = sim time / wall time of the call (target >= 2x); and
  the motion-only factor (stamp span over the receive-time span of those
  joint_states, without the planning and answer latency);
- CPU seconds of each node per sim second (from /proc).

Every process is stopped at the end (SIGINT, then SIGKILL of its own
process group), also on errors and Ctrl-C.

Run: ``.venv/bin/python bench/bench_suite_rtf.py [--quick] [--no-observer] [--domain N]``.
"""

import argparse
import os
import random
import signal
import statistics
import subprocess
import sys
import tempfile
import threading
import time
from pathlib import Path
from _report import table  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]
BIN = Path(sys.executable).parent
TARGET_RTF = 2.0
DOMAINS = list(range(71, 81))

# Joint moves (deg, velocity); every series starts and ends at home.
HOME = [0, 0, 60, 0, 60, 0, 45, 0]
MOVES = [
    ([90, 30, -40, 60, 10, 45, -30, 20], 1.0),
    (HOME, 1.0),
    ([-60, -20, 30, -45, 80, -30, 60, -40], 0.5),
    (HOME, 0.5),
    ([20, 25, 50, 30, 45, -20, 35, 10], 1.0),
    (HOME, 1.0),
]
QUICK_MOVES = [MOVES[0], MOVES[1]]
# Variables that could send DDS traffic off loopback (peers, XML profiles) or override the range.
UNSAFE_VARIABLES = ("ROS_STATIC_PEERS", "FASTRTPS_DEFAULT_PROFILES_FILE", "FASTDDS_DEFAULT_PROFILES_FILE",
                    "RMW_FASTRTPS_USE_QOS_FROM_XML", "ROS_LOCALHOST_ONLY", "CYCLONEDDS_URI")


def loopback_env(domain):
    """The environment of this process and of every node: loopback discovery, private domain."""
    env = os.environ.copy()
    for key in UNSAFE_VARIABLES:
        env.pop(key, None)
    env["ROS_AUTOMATIC_DISCOVERY_RANGE"] = "LOCALHOST"
    env["ROS_DOMAIN_ID"] = str(domain)
    return env


class Node:
    """One suite node as a subprocess in its own session (so its group can be killed, and only it)."""

    def __init__(self, executable, ros_args, env):
        self.name = executable
        self.log = tempfile.NamedTemporaryFile("w+", prefix=f"bench-{executable}-", suffix=".log", delete=False)
        args = [str(BIN / executable), "--ros-args", "--log-level", "warn", *ros_args]
        self.process = subprocess.Popen(args, stdout=self.log, stderr=subprocess.STDOUT, env=env,
                                        start_new_session=True, cwd=str(ROOT))

    def alive(self):
        return self.process.poll() is None

    def output(self):
        self.log.flush()
        return Path(self.log.name).read_text(errors="replace")

    def stop(self, timeout=10.0):
        """SIGINT, then SIGKILL of its process group; returns (exit code, how)."""
        how = "exited before"
        if self.process.poll() is None:
            how = "SIGINT"
            self.process.send_signal(signal.SIGINT)
            try:
                self.process.wait(timeout)
            except subprocess.TimeoutExpired:
                how = "SIGKILL"
                try:
                    os.killpg(self.process.pid, signal.SIGKILL)
                except ProcessLookupError:
                    pass
                self.process.wait(timeout)
        return self.process.returncode, how


def cpu_seconds(pid):
    """User + system CPU time (s) of a process, all its threads, from /proc."""
    try:
        fields = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()
    except OSError:
        return float("nan")
    return (int(fields[11]) + int(fields[12])) / os.sysconf("SC_CLK_TCK")


def probe_domain(rclpy, domain, wait_s=1.5):
    """Names of the ROS nodes seen on ``domain`` within ``wait_s`` (own probe node excluded)."""
    context = rclpy.Context()
    rclpy.init(context=context, domain_id=domain)
    try:
        node = rclpy.create_node("dexter_bench_domain_probe", context=context)
        deadline = time.monotonic() + wait_s
        names = []
        while time.monotonic() < deadline:
            names = [n for n in node.get_node_names() if n != "dexter_bench_domain_probe"]
            if names:
                break
            time.sleep(0.1)
        node.destroy_node()
        return names
    finally:
        rclpy.shutdown(context=context)


class Client:
    """rclpy client spun in a background thread (calls wait on futures)."""

    def __init__(self, rclpy, observe_states=True):
        from rclpy.executors import SingleThreadedExecutor
        from rclpy.qos import HistoryPolicy, QoSProfile, ReliabilityPolicy
        from sensor_msgs.msg import JointState

        from dexter_interfaces.msg import MotionStatus

        self.node = rclpy.create_node("dexter_bench_rtf_client")
        self.lock = threading.Lock()
        self.states = []    # (stamp_ns, wall monotonic s)
        self.statuses = []  # (motion_id, state, stamp_ns, message)
        best_effort = QoSProfile(depth=100, reliability=ReliabilityPolicy.BEST_EFFORT, history=HistoryPolicy.KEEP_LAST)
        reliable = QoSProfile(depth=100, reliability=ReliabilityPolicy.RELIABLE, history=HistoryPolicy.KEEP_LAST)
        if observe_states:
            self.node.create_subscription(JointState, "/dexter/joint_states", self._on_state, best_effort)
        self.node.create_subscription(MotionStatus, "/dexter/motion_status", self._on_status, reliable)
        self.executor = SingleThreadedExecutor()
        self.executor.add_node(self.node)
        self._stop = threading.Event()
        self.thread = threading.Thread(target=self._spin, daemon=True)
        self.thread.start()
        self.clients = {}

    def _spin(self):
        # spin_once in a loop so that close() can end it from the main thread without racing the executor.
        while not self._stop.is_set():
            self.executor.spin_once(timeout_sec=0.05)

    def _on_state(self, msg):
        now = time.monotonic()
        stamp = msg.header.stamp.sec * 1_000_000_000 + msg.header.stamp.nanosec
        with self.lock:
            self.states.append((stamp, now))

    def _on_status(self, msg):
        stamp = msg.stamp.sec * 1_000_000_000 + msg.stamp.nanosec
        with self.lock:
            self.statuses.append((msg.motion_id, msg.state, stamp, msg.message))

    def call(self, srv_type, name, request, timeout):
        client = self.clients.get(name)
        if client is None:
            client = self.clients[name] = self.node.create_client(srv_type, name)
        if not client.wait_for_service(timeout_sec=timeout):
            raise TimeoutError(f"service {name} not available after {timeout} s")
        done = threading.Event()
        future = client.call_async(request)
        future.add_done_callback(lambda _: done.set())
        if not done.wait(timeout):
            raise TimeoutError(f"service {name} did not answer within {timeout} s")
        return future.result()

    def close(self):
        self._stop.set()
        self.thread.join(timeout=5.0)
        self.executor.shutdown(timeout_sec=5.0)
        self.node.destroy_node()


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--quick", action="store_true", help="two moves instead of six")
    parser.add_argument("--no-observer", action="store_true",
                        help="do not subscribe to joint_states (sim time from motion_status stamps only), "
                             "to see what the observer costs")
    parser.add_argument("--domain", type=int, default=None, help="ROS_DOMAIN_ID to use (default: a free one, 71-80)")
    args = parser.parse_args(argv)
    moves = QUICK_MOVES if args.quick else MOVES
    wall0 = time.perf_counter()

    # This process talks DDS too: same environment before rclpy is imported.
    for key in UNSAFE_VARIABLES:
        os.environ.pop(key, None)
    os.environ["ROS_AUTOMATIC_DISCOVERY_RANGE"] = "LOCALHOST"
    import rclpy

    if args.domain is not None:
        domain, seen = args.domain, probe_domain(rclpy, args.domain)
        if seen:
            print(f"warning: domain {domain} already has nodes {seen}")
    else:
        candidates = DOMAINS[:]
        random.SystemRandom().shuffle(candidates)
        domain = None
        for d in candidates:
            if not probe_domain(rclpy, d):
                domain = d
                break
        if domain is None:
            print("no free ROS domain in 71-80 (every one has nodes): giving up")
            return 2
    env = loopback_env(domain)
    os.environ["ROS_DOMAIN_ID"] = str(domain)

    from dexter_interfaces.srv import MoveArmQ, ReadArmQ

    nodes = []
    client = None
    rows, results, failures = [], [], []
    try:
        t_start = time.monotonic()
        nodes.append(Node("dexter_driver", ["-p", "mode:=fast"], env))
        nodes.append(Node("dexter_planner", [], env))
        nodes.append(Node("dexter_controller", [], env))
        rclpy.init(domain_id=domain)
        client = Client(rclpy, observe_states=not args.no_observer)
        client.call(ReadArmQ, "/dexter/read_arm_q", ReadArmQ.Request(), timeout=60.0)
        # The driver refuses moves until it sees the planner's and the controller's subscriptions.
        deadline = time.monotonic() + 60.0
        while True:
            names = set(client.node.get_node_names())
            if {"dexter_driver", "dexter_planner", "dexter_controller"} <= names:
                break
            if time.monotonic() > deadline:
                raise TimeoutError(f"suite did not come up in 60 s; nodes seen: {sorted(names)}")
            dead = [n.name for n in nodes if not n.alive()]
            if dead:
                raise RuntimeError(f"node(s) exited during start-up: {dead}")
            time.sleep(0.1)
        startup = time.monotonic() - t_start
        print(f"Dexter suite real-time factor benchmark: driver mode fast, ROS_DOMAIN_ID={domain}, "
              f"ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST; suite up in {startup:.1f} s wall"
              + ("; no joint_states subscription (--no-observer)" if args.no_observer else ""))
        print()

        cpu_total = {n.name: 0.0 for n in nodes}
        sim_total = wall_total = 0.0
        for i, (q, velocity) in enumerate(moves):
            request = MoveArmQ.Request(q=[float(v) for v in q], velocity=float(velocity), wait=True)
            for attempt in range(20):
                with client.lock:
                    n_states0, n_status0 = len(client.states), len(client.statuses)
                cpu0 = {n.name: cpu_seconds(n.process.pid) for n in nodes}
                w0 = time.monotonic()
                response = client.call(MoveArmQ, "/dexter/move_arm_q", request, timeout=120.0)
                w1 = time.monotonic()
                cpu1 = {n.name: cpu_seconds(n.process.pid) for n in nodes}
                if response.success or "not running" not in response.message or attempt == 19:
                    break
                time.sleep(0.25)  # discovery still settling
            time.sleep(0.05)  # the last messages in flight
            with client.lock:
                statuses = client.statuses[n_status0:]
                received = client.states[n_states0:]
            wall = w1 - w0
            accepted = [s for s in statuses if s[1] == 0]
            terminal = [s for s in statuses if s[1] >= 2]
            sim_st = ((terminal[-1][2] - accepted[0][2]) * 1e-9) if accepted and terminal else float("nan")
            planned = float("nan")
            if accepted and accepted[0][3].startswith("trajectory of "):
                planned = float(accepted[0][3].split()[2])
            # The motion's joint_states: stamped from the request (the driver publishes the start state again
            # when the controller accepts) to the terminal status; after it the idle driver runs on at
            # fast_idle_rtf until the answer is delivered (that wall time stays in the call).
            start_ns = accepted[0][2] if accepted else -1
            end_ns = terminal[-1][2] if terminal else 1 << 62
            window = [st for st in received if st[1] <= w1 and start_ns <= st[0] <= end_ns]
            sim_js = (window[-1][0] - window[0][0]) * 1e-9 if len(window) >= 2 else float("nan")
            motion_rtf = float("nan")
            if len(window) >= 2 and window[-1][1] > window[0][1]:
                motion_rtf = (window[-1][0] - window[0][0]) * 1e-9 / (window[-1][1] - window[0][1])
            if args.no_observer:
                sim_js = sim_st
            rtf = sim_js / wall
            if response.success:
                sim_total += sim_js
                wall_total += wall
                for name in cpu_total:
                    cpu_total[name] += cpu1[name] - cpu0[name]
            results.append(dict(rtf=rtf, motion_rtf=motion_rtf, ok=response.success))
            if not response.success:
                failures.append(f"move {i + 1}: {response.message}")
            rows.append([i + 1, "[" + " ".join(f"{v:g}" for v in q) + "]", f"{velocity:.1f}",
                         "ok" if response.success else "FAILED", f"{planned:.3f}", f"{sim_js:.3f}", f"{sim_st:.3f}",
                         f"{wall:.3f}", f"{rtf:.2f}", f"{motion_rtf:.2f}", len(window)])

        source = "status, no observer" if args.no_observer else "joint_states"
        print(table(["#", "goal q deg", "vel", "result", "planned s", f"sim s ({source})", "sim s (status)",
                     "wall s (call)", "RTF", "RTF motion only", "states rx"], rows, "ll" + "r" * 9))
        for f in failures:
            print(f"  ! {f}")
        print()
        rtfs = [r["rtf"] for r in results if r["ok"]]
        motion = [r["motion_rtf"] for r in results if r["ok"]]
        median = statistics.median(rtfs) if rtfs else float("nan")
        print(table(["figure", "median", "min", "max", "target", "verdict"], [
            ["real-time factor during motions (sim s / wall s of the call)", f"{median:.2f}",
             f"{min(rtfs):.2f}" if rtfs else "-", f"{max(rtfs):.2f}" if rtfs else "-", f">= {TARGET_RTF:.0f}x",
             "PASS" if rtfs and median >= TARGET_RTF and not failures else "FAIL"],
            ["motion-only RTF (joint_states stamp span / receive span)",
             f"{statistics.median(motion):.2f}" if motion else "-", f"{min(motion):.2f}" if motion else "-",
             f"{max(motion):.2f}" if motion else "-", "-", ""],
        ]))
        print(f"(verdict on the median; {sum(r >= TARGET_RTF for r in rtfs)}/{len(rtfs)} moves individually "
              f">= {TARGET_RTF:.0f}x; machine: {os.cpu_count()} CPUs, load average "
              f"{' '.join(f'{v:.2f}' for v in os.getloadavg())} at the end)")
        if sim_total > 0:
            print()
            print(table(["node", "CPU s per sim s", "CPU s per wall s of the calls"],
                        [[name, f"{cpu / sim_total:.3f}", f"{cpu / wall_total:.3f}"]
                         for name, cpu in cpu_total.items()]))
    except BaseException:
        for n in nodes:
            out = n.output().strip()
            if out:
                print(f"--- {n.name} log:\n{out[-3000:]}", file=sys.stderr)
        raise
    finally:
        if client is not None:
            client.close()
        if rclpy.ok():
            rclpy.shutdown()
        stops = [(n.name, *n.stop()) for n in nodes]
        if stops:
            print("\nshutdown: " + "; ".join(f"{name} exit {code} ({how})" for name, code, how in stops))
            left = [n.name for n in nodes if n.alive()]
            if left:
                print(f"warning: still running: {left}")
            else:
                for n in nodes:
                    Path(n.log.name).unlink(missing_ok=True)
        print(f"benchmark wall time {time.perf_counter() - wall0:.1f} s")
    return 0 if not failures else 1


if __name__ == "__main__":
    sys.exit(main())
