"""One run of the whole suite for ``bench_suite_rtf``: joint, move_arm_c and move_arm_c7 moves on one transmission.

Each move starts and ends at home (a move out, then its way back, both
measured). Per move: sim time of the motion (joint_states stamps from the
motion's accepted status to its terminal one; motion_status stamps as a
cross-check), wall time of the service call, their ratio (the real-time
factor) and the motion-only factor (stamp span over the receive-time span of
those states, without planning and answer latency), and the lockstep legs of
:class:`_cycle.Timeline`. Then the first move of each kind again, profiled
with py-spy (not counted in the factors or the CPU).
"""

import dataclasses
import time

from _cycle import (Profile, Timeline, add_thread_cpu, controller_profile, driver_profile,
                    per_state_us, py_spy, thread_cpu, thread_groups)

from dexter_testing.client import RosClient, stamp_ns, wait_until
from dexter_testing.suite import NAMESPACE, Suite, move_arm_c, move_arm_c7, move_arm_q, read_c

#: Joint moves (deg, velocity ratio), out and back home.
HOME = [0, 0, 60, 0, 60, 0, 45, 0]
JOINT_MOVES = [
    ([90, 30, -40, 60, 10, 45, -30, 20], 1.0),
    (HOME, 1.0),
    ([-60, -20, 30, -45, 80, -30, 60, -40], 0.5),
    (HOME, 0.5),
    ([20, 25, 50, 30, 45, -20, 35, 10], 1.0),
    (HOME, 1.0),
]
#: move_arm_c goals: offset of the pose from home (mm, deg) and of the elbow angle (deg); each one out and back.
CARTESIAN_MOVES = [
    ([-60, -80, 120, 10, -8, 5], 5.0),
    ([80, 60, -60, -10, 5, 0], -5.0),
    ([0, 120, 80, 0, 10, -10], 0.0),
]
#: move_arm_c7 goals: pose offset (mm, deg), elbow offset (deg), J0 offset from home (deg); out and back.
CARTESIAN_J0_MOVES = [
    ([0, -50, 80, 0, 0, 0], 0.0, 12.0),
    ([30, 0, 60, 0, 0, 0], 0.0, 0.0),
    ([-40, 60, -50, 5, 0, 0], 0.0, -10.0),
]
#: Velocity ratio of the Cartesian moves (0.2 m/s at 1.0).
CARTESIAN_VELOCITY = 1.0
KINDS = ("move_arm_q", "move_arm_c", "move_arm_c7")
#: Sim time between two states, ns (state_rate_hz 250).
STATE_PERIOD_NS = 4_000_000


@dataclasses.dataclass
class Move:
    """One service call of the series: ``kind`` (a name of :data:`KINDS`), what it is, and how to call it."""

    kind: str
    label: str
    call: object  # client -> response


@dataclasses.dataclass
class MoveFigures:
    """What one move measured."""

    move: Move
    ok: bool
    message: str
    planned_s: float    # planned duration (the accepted status), s
    sim_s: float        # joint_states stamp span of the motion, s
    sim_status_s: float # motion_status stamp span (accepted -> terminal), s
    wall_s: float       # wall time of the service call, s
    motion_rtf: float   # stamp span / receive span of the motion's joint_states
    states: int         # joint_states received in the motion
    legs: list          # (period, controller leg, driver leg) of each lockstep period, ns

    @property
    def rtf(self):
        """Real-time factor of the call: sim s / wall s."""
        return self.sim_s / self.wall_s


@dataclasses.dataclass
class TransmissionRun:
    """Everything one suite start measured."""

    transmission: str
    startup_s: float
    moves: list
    cpu_s: dict          # node -> CPU s over the successful measured moves
    sim_s: float         # their sim time, s
    wall_s: float        # their wall time, s
    kind_sim_s: dict     # kind -> sim time of its successful moves, s
    thread_cpu_s: dict   # kind -> "driver" / "controller" -> {thread group: CPU s} over those moves
    profile: dict        # kind -> {"driver" / "controller": {part: us per state}, "legs": [...]}; empty: no py-spy
    profile_notes: list  # what was profiled, or why not
    shutdown: str = ""   # how each node exited


def series(quick, p0, elbow0):
    """The moves of one run: ``{kind: [Move, ...]}``; ``p0``, ``elbow0``: the home pose (mm, deg) and elbow."""
    joint = JOINT_MOVES[:2] if quick else JOINT_MOVES
    pairs = 1 if quick else len(CARTESIAN_MOVES)
    moves = {kind: [] for kind in KINDS}
    for q, velocity in joint:
        moves["move_arm_q"].append(Move("move_arm_q", f"q {fmt(q)} vel {velocity:g}",
                                        lambda c, q=q, v=velocity: move_arm_q(c, q, v, discovery_timeout=0.0)))
    for offset, elbow in CARTESIAN_MOVES[:pairs]:
        goal = [a + b for a, b in zip(p0, offset)]
        moves["move_arm_c"] += [
            Move("move_arm_c", f"home + {fmt(offset)}, elbow {elbow:+g}",
                 lambda c, g=goal, e=elbow0 + elbow: move_arm_c(c, g, e, CARTESIAN_VELOCITY)),
            Move("move_arm_c", "back home", lambda c: move_arm_c(c, p0, elbow0, CARTESIAN_VELOCITY))]
    for offset, elbow, j0 in CARTESIAN_J0_MOVES[:pairs]:
        goal = [a + b for a, b in zip(p0, offset)]
        moves["move_arm_c7"] += [
            Move("move_arm_c7", f"home + {fmt(offset)}, elbow {elbow:+g}, j0 {j0:+g}",
                 lambda c, g=goal, e=elbow0 + elbow, j=HOME[0] + j0: move_arm_c7(c, g, e, j, CARTESIAN_VELOCITY)),
            Move("move_arm_c7", "back home", lambda c: move_arm_c7(c, p0, elbow0, HOME[0], CARTESIAN_VELOCITY))]
    return moves


def fmt(values):
    """``[a b c]`` of numbers."""
    return "[" + " ".join(f"{v:g}" for v in values) + "]"


def measure(client, timeline, statuses, move):
    """Run ``move`` and measure it (:class:`MoveFigures`)."""
    from dexter_interfaces.msg import MotionStatus

    n_states, n_commands, n_status = len(timeline.states), len(timeline.commands), len(statuses)
    w0 = time.monotonic()
    response = move.call(client)
    w1 = time.monotonic()
    try:  # the last messages in flight
        wait_until(lambda: any(s[1] >= MotionStatus.SUCCEEDED for s in statuses[n_status:]), 5.0,
                   what="the terminal status")
    except TimeoutError:
        pass  # reported as nan below
    time.sleep(0.05)
    motion = statuses[n_status:]
    accepted = [s for s in motion if s[1] == MotionStatus.ACCEPTED]
    terminal = [s for s in motion if s[1] >= MotionStatus.SUCCEEDED]
    nan = float("nan")
    sim_status = (terminal[-1][2] - accepted[0][2]) * 1e-9 if accepted and terminal else nan
    planned = nan
    if accepted and accepted[0][3].startswith("trajectory of "):
        planned = float(accepted[0][3].split()[2])
    # The motion's joint_states: stamped from the accepted status (the driver publishes the start state again
    # when the controller accepts) to the terminal one; after it the idle driver runs on at fast_idle_rtf
    # until the answer is delivered (that wall time stays in the call).
    start_ns = accepted[0][2] if accepted else -1
    end_ns = terminal[-1][2] if terminal else 1 << 62
    window = [(s[0], s[2]) for s in timeline.states[n_states:] if s[2] <= w1 and start_ns <= s[0] <= end_ns]
    sim = (window[-1][0] - window[0][0]) * 1e-9 if len(window) >= 2 else nan
    motion_rtf = nan
    if len(window) >= 2 and window[-1][1] > window[0][1]:
        motion_rtf = (window[-1][0] - window[0][0]) * 1e-9 / (window[-1][1] - window[0][1])
    legs = timeline.legs(n_states, n_commands, start_ns, end_ns, STATE_PERIOD_NS)
    return MoveFigures(move, response.success, response.message, planned, sim, sim_status, w1 - w0, motion_rtf,
                       len(window), legs)


def run(transmission, quick, profile=True, commands=True, keep_profiles=None):
    """Start the suite on ``transmission``, run the series, then a profiled move of each kind; returns a
    TransmissionRun.

    ``commands``: observe joint_command (the legs); ``keep_profiles``: folder for py-spy's stacks."""
    import rclpy

    from dexter_interfaces.msg import MotionStatus

    suite = client = result = None
    t_start = time.monotonic()
    try:
        suite = Suite(driver_params={"transmission": transmission})
        rclpy.init()
        client = RosClient("dexter_bench_rtf_client")
        timeline = Timeline(client, NAMESPACE, commands=commands)
        statuses = client.collect(MotionStatus, f"{NAMESPACE}/motion_status", depth=100,
                                  transform=lambda m: (m.motion_id, m.state, stamp_ns(m), m.message))
        suite.wait_ready(client)
        warm_up = move_arm_q(client, HOME, 1.0, discovery_timeout=30.0)
        if not warm_up.success:
            raise RuntimeError(f"the first move (home) failed: {warm_up.message}")
        startup = time.monotonic() - t_start
        p0, elbow0 = read_c(client)
        nodes = suite.nodes
        cpu = {name: 0.0 for name in nodes}
        kind_sim = {kind: 0.0 for kind in KINDS}
        threads = {kind: {"driver": {}, "controller": {}} for kind in KINDS}
        sim = wall = 0.0
        figures = []
        for kind, moves in series(quick, list(p0), elbow0).items():
            for move in moves:
                cpu0 = {name: node.cpu_seconds() for name, node in nodes.items()}
                threads0 = {name: thread_cpu(nodes[name].pid) for name in threads[kind]}
                figure = measure(client, timeline, statuses, move)
                cpu1 = {name: node.cpu_seconds() for name, node in nodes.items()}
                threads1 = {name: thread_cpu(nodes[name].pid) for name in threads[kind]}
                figures.append(figure)
                if figure.ok:
                    sim, wall = sim + figure.sim_s, wall + figure.wall_s
                    kind_sim[kind] += figure.sim_s
                    for name in cpu:
                        cpu[name] += cpu1[name] - cpu0[name]
                    for name, total in threads[kind].items():
                        add_thread_cpu(total, threads0[name], threads1[name])
        groups = {kind: {name: thread_groups(total, nodes[name].pid, loop=name == "driver")
                         for name, total in by_node.items()}
                  for kind, by_node in threads.items()}
        parts, notes = {}, []
        if not profile:
            notes.append("not profiled (--no-profile)")
        elif py_spy() is None:
            notes.append("py-spy not installed (pip install -r requirements-bench.txt)")
        else:
            for kind, moves in series(True, list(p0), elbow0).items():
                kind_parts, note = profiled_move(client, suite, timeline, statuses, moves,
                                                 keep_profiles, f"{transmission}-{kind}-")
                if kind_parts:
                    parts[kind] = kind_parts
                notes.append(f"{kind}: {note}")
        result = TransmissionRun(transmission, startup, figures, cpu, sim, wall, kind_sim, groups, parts, notes)
        return result
    except BaseException:
        for name, node in (suite.nodes.items() if suite is not None else ()):
            out = node.output().strip()
            if out:
                print(f"--- {name} log:\n{out[-3000:]}")
        raise
    finally:
        if client is not None:
            client.close()
        if rclpy.ok():
            rclpy.shutdown()
        if suite is not None:
            codes = suite.stop()
            shutdown = "; ".join(f"{name} exit {code} ({suite.nodes[name].stopped_by})" for name, code in codes.items())
            if result is not None:
                result.shutdown = shutdown
            else:
                print(f"shutdown: {shutdown}")


def profiled_move(client, suite, timeline, statuses, moves, keep=None, prefix=""):
    """The first of ``moves`` (a move out), sampled by py-spy in the driver and the controller, then the second
    (its way back home, not sampled; ``keep``, ``prefix``: see :class:`_cycle.Profile`); returns
    ``({"driver" | "controller": {part: us per state}, "legs": the move's lockstep legs}, note)``."""
    pids = suite.process_ids()
    profile = Profile({"driver": pids["driver"], "controller": pids["controller"]}, keep, prefix)
    figure = measure(client, timeline, statuses, moves[0])
    counts = profile.stop()
    states = timeline.states_between(profile.started, profile.stopped)
    wall = profile.stopped - profile.started
    back = moves[1].call(client)
    if not figure.ok or not back.success:
        return {}, f"the profiled move failed: {figure.message} / {back.message}"
    driver, controller = driver_profile(counts["driver"]), controller_profile(counts["controller"])
    parts = {"driver": per_state_us(*driver, wall, states), "controller": per_state_us(*controller, wall, states),
             "legs": figure.legs}
    note = (f"{moves[0].label}, RTF {figure.rtf:.2f}; {states} states in {wall:.2f} s wall, {driver[1]} driver "
            f"loop / {controller[1]} controller samples")
    return parts, note
