"""Real-time factor of the whole suite in fast mode (lockstep driver <-> controller), against the transport floor.

In one run, in a private ``ROS_DOMAIN_ID`` from 60-80 (the first one, in
random order, on which no ROS node is seen; ``--domain`` to force one) with
``ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST`` (forced; ``ROS_STATIC_PEERS`` and
DDS profile variables removed):

1. **The floor** (:mod:`dexter_testing.transport_floor`): two bare processes
   do the lockstep's exchange with no work, an 8-joint JointState out and a
   JointCommand of the controller's size back, each waited for, at the suite's
   QoS; by wait sets and raw bytes (the fastest rclpy allows) and by
   ``spin_once`` and messages (the executor path). Round trip median / p90 and
   the real-time factor it allows at the 4 ms state period (period / round trip).
2. **The suite**, once per transmission (driver ``transmission:=rigid`` and
   ``cable``; ``dexter_testing.suite.Suite``): after a first move home,
   ``move_arm_q``, ``move_arm_c`` and ``move_arm_c7`` moves from home and back
   (``_suite_run``), each measured: sim time of the motion (joint_states stamps
   from its accepted status to its terminal one; motion_status stamps as a
   cross-check), wall time of the call, RTF = sim / wall (the driver pauses the
   simulation while the planner works, and after the terminal status runs on
   at ``fast_idle_rtf`` until the answer is delivered: both stay in the wall
   time) and the motion-only RTF (stamp span over receive span of the motion's
   joint_states). Per move kind: the median RTF over its moves, its ratio to
   the floor's, and the verdict (>= 10x).
3. **Per cycle** (``_cycle``): where one state period's wall time goes. The
   legs from the DDS source timestamps of joint_states and joint_command seen
   by the bench (over the measured moves); the parts from py-spy samples of
   the driver's loop thread and the controller's joint_states thread during one extra
   move of each kind (not counted above; ``--no-profile`` to skip); the hops
   are what the legs leave; the CPU of each thread of the two nodes per state.
4. **Totals**: CPU s of each node per sim s over the measured moves (from
   /proc; target <= 0.05), with the load averages at the start and the end.

Every process is stopped at the end (SIGINT, then SIGKILL of its own process
group), also on errors and Ctrl-C.

Run: ``.venv/bin/python bench/bench_suite_rtf.py [--quick] [--no-profile] [--no-command-observer] [--domain N]``.
"""

import argparse
import os
import statistics
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))

from _cycle import PROFILE_RATE_HZ, load_line, mean_us, median_us  # noqa: E402
from _report import pct, table  # noqa: E402
from _suite_run import KINDS, STATE_PERIOD_NS, run  # noqa: E402

from dexter_testing import transport_floor  # noqa: E402
from dexter_testing.environment import BENCH_DOMAINS, isolate  # noqa: E402

TARGET_RTF = 10.0
TARGET_CPU_S_PER_SIM_S = 0.05
TRANSMISSIONS = ("rigid", "cable")
PERIOD_US = STATE_PERIOD_NS * 1e-3


def f(value, digits=1):
    """A figure, or ``-`` when there is none."""
    return "-" if value is None or value != value else f"{value:.{digits}f}"


def floor_section(rounds):
    """Measure and print the floor; returns ``{path: ping figures}``."""
    rows, floors = [], {}
    for path in ("raw", "executor"):
        ping, echo = transport_floor.measure(path, rounds)
        floors[path] = ping
        rt = ping["round_trip_us"]
        rows.append([path, ping["rounds"], ping["lost"], f(rt["median"]), f(rt["p90"]), f(rt["p99"]),
                     f(PERIOD_US / rt["median"], 2), f(PERIOD_US / rt["p90"], 2),
                     f(echo["turnaround_us"]["median"]), f(ping["cpu_us_per_round"]),
                     f(echo["cpu_us_per_answer"])])
        command_bytes = echo["command_bytes"]
    print(f"== The floor: 8-joint JointState out, JointCommand of {command_bytes} bytes back (the controller's "
          "horizon), each waited for; suite QoS; no work ==")
    print(table(["path", "round trips", "lost", "median us", "p90 us", "p99 us", "RTF allowed (median)",
                 "RTF allowed (p90)", "echo take->published us", "driver-end CPU us/round",
                 "controller-end CPU us/round"], rows))
    print("(raw: wait sets without an executor, serialised bytes published and taken; executor: spin_once, "
          "messages deserialised and published as objects; RTF allowed = 4 ms / round trip; echo take->published: "
          "raw: take to publish returned, executor: the callback only)")
    return floors


def moves_section(result):
    """Print one transmission's moves."""
    rows = []
    for i, m in enumerate(result.moves):
        rows.append([i + 1, m.move.kind, m.move.label, "ok" if m.ok else "FAILED", f(m.planned_s, 3), f(m.sim_s, 3),
                     f(m.sim_status_s, 3), f(m.wall_s, 3), f(m.rtf, 2), f(m.motion_rtf, 2), m.states])
    print(f"== The suite, transmission {result.transmission}: up and a first move home in "
          f"{result.startup_s:.1f} s wall ==")
    print(table(["#", "kind", "move", "result", "planned s", "sim s (joint_states)", "sim s (status)",
                 "wall s (call)", "RTF", "RTF motion only", "states rx"], rows, "lll" + "r" * 8))
    for i, m in enumerate(result.moves):
        if not m.ok:
            print(f"  ! move {i + 1}: {m.message}")
    print(f"(shutdown: {result.shutdown})")


def cycle_section(result, floors):
    """Print where one state period goes, per move kind, for one transmission."""
    measured = {kind: [leg for m in result.moves if m.ok and m.move.kind == kind for leg in m.legs] for kind in KINDS}
    profiled = {kind: result.profile.get(kind, {}).get("legs", []) for kind in KINDS}
    sampled = "py-spy: share of the thread's samples x wall per state"
    on_path = ("take", "compute", "publish", "state handling, other")
    rows = []

    def add(label, how, cell):
        rows.append([label, *[cell(kind) for kind in KINDS], how])

    def leg(legs, i):
        def cell(kind):
            values = [leg[i] for leg in legs[kind]]
            return f"{f(mean_us(values), 0)} ({f(median_us(values), 0)} / {f(pct(values, 90) * 1e-3, 0)})"
        return cell

    def part(node, name, kind):
        profile = result.profile.get(kind, {}).get(node)
        return profile.get(name, 0.0) if profile else None

    def sampled_part(node, name):
        return lambda kind: f(part(node, name, kind))

    def hop(i, node, names):
        def cell(kind):
            values = [part(node, name, kind) for name in names]
            return f(None if None in values else mean_us([leg[i] for leg in profiled[kind]]) - sum(values))
        return cell

    add("state period (wall), measured moves", "source timestamps: state k+1 written - state k written",
        leg(measured, 0))
    add("controller leg, measured moves", "source timestamps: command written - state written", leg(measured, 1))
    add("driver leg, measured moves", "source timestamps: next state written - command written", leg(measured, 2))
    add("state period, the profiled move", "the same, py-spy attached", leg(profiled, 0))
    add("controller leg, the profiled move", "the same, py-spy attached", leg(profiled, 1))
    add("  hop joint_states -> controller (estimate)", "the leg - the controller's parts below",
        hop(1, "controller", on_path))
    for name in on_path:
        add(f"  controller {name}", sampled, sampled_part("controller", name))
    add("driver leg, the profiled move", "the same, py-spy attached", leg(profiled, 2))
    add("  hop joint_command -> driver (estimate)", "the leg - the driver's take, steps and rest of the loop",
        hop(2, "driver", ("take", "steps", "loop, other")))
    for name in ("take", "steps", "loop, other"):
        add(f"  driver {name}" + (" (4 servo steps)" if name == "steps" else ""), sampled,
            sampled_part("driver", name))
    for name, label, how in (
            ("publish joint_states", "driver publish joint_states (write, delivery)",
             "; after the write: overlaps the controller leg"),
            ("publish, rest", "driver publish, rest (/clock, optional streams)", ""),
            ("wait for the command", "driver waiting for the command", "")):
        add(label, sampled + how, sampled_part("driver", name))
    for node in ("driver", "controller"):
        groups = sorted({g for kind in KINDS for g, s in result.thread_cpu_s[kind][node].items() if s > 0})
        for group in groups:
            def cpu(kind, node=node, group=group):
                states = result.kind_sim_s[kind] * 1e9 / STATE_PERIOD_NS
                seconds = result.thread_cpu_s[kind][node].get(group, 0.0)
                return f(1e6 * seconds / states if states else None)
            add(f"CPU {node}, {group}", "/proc per thread, measured moves, per state of motion", cpu)
    print(f"-- per cycle, {result.transmission}: us per state period by move kind; legs as mean (median / p90) "
          f"over {' / '.join(str(len(measured[k])) for k in KINDS)} lockstep periods of the measured moves --")
    print(table(["part", *KINDS, "how"], rows, "l" + "r" * len(KINDS) + "l"))
    print(f"(floor for comparison: the raw round trip, two hops and both ends' raw take and publish, "
          f"{floors['raw']['round_trip_us']['median']:.0f} us median. Profiled at {PROFILE_RATE_HZ} Hz, each kind's "
          "first move again: " + "; ".join(result.profile_notes) + ". '-': needs the profile (py-spy) or the "
          "joint_command observer. A sampled part is the wall time its thread spent there, waits for a CPU or the "
          "GIL included, per state of the sampled stretch; a hop is what its leg leaves of it, so it carries any "
          "part of the other end that overlaps the leg. CPU: the whole calls (planning, idle states included) "
          "over the motion's states)")


def summary(results, floors, load_start):
    """The verdicts: RTF per move kind and transmission against the target and the floor, CPU per node."""
    floor_rtf = PERIOD_US / floors["raw"]["round_trip_us"]["median"]
    rows, passed = [], True
    for result in results:
        for kind in KINDS:
            done = [m for m in result.moves if m.move.kind == kind and m.ok]
            failed = sum(1 for m in result.moves if m.move.kind == kind and not m.ok)
            rtf = statistics.median([m.rtf for m in done]) if done else float("nan")
            motion = statistics.median([m.motion_rtf for m in done]) if done else float("nan")
            ok = bool(done) and not failed and rtf >= TARGET_RTF
            passed &= ok
            rows.append([result.transmission, kind, f"{len(done)}/{len(done) + failed}", f(rtf, 2), f(motion, 2),
                         f(rtf / floor_rtf, 3), f">= {TARGET_RTF:g}x", "PASS" if ok else "FAIL"])
    print(f"== Summary: RTF per move kind (median over its moves), floor {floor_rtf:.2f}x (raw, median) ==")
    print(table(["transmission", "kind", "moves ok", "RTF", "RTF motion only", "RTF / floor RTF", "target",
                 "verdict"], rows))
    rows = []
    for result in results:
        for name, cpu in result.cpu_s.items():
            per_sim = cpu / result.sim_s if result.sim_s > 0 else float("nan")
            ok = per_sim <= TARGET_CPU_S_PER_SIM_S
            passed &= ok
            rows.append([result.transmission, name, f(per_sim, 3),
                         f(cpu / result.wall_s, 3) if result.wall_s > 0 else "-",
                         f"<= {TARGET_CPU_S_PER_SIM_S:g}", "PASS" if ok else "FAIL"])
    print()
    print(table(["transmission", "node", "CPU s per sim s", "CPU s per wall s of the calls", "target", "verdict"],
                rows))
    print(f"(machine: {load_start} at the start, {load_line()} at the end)")
    return passed


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--quick", action="store_true",
                        help="one move out and back per kind, 1000 floor round trips (default: three, 3000)")
    parser.add_argument("--no-profile", action="store_true", help="no py-spy move (no per-cycle parts)")
    parser.add_argument("--no-command-observer", action="store_true",
                        help="no joint_command subscription (no legs; joint_states is still observed)")
    parser.add_argument("--keep-profiles", type=Path, default=None, metavar="DIR",
                        help="copy py-spy's collapsed stacks of the profiled moves to DIR")
    parser.add_argument("--domain", type=int, default=None, help="ROS_DOMAIN_ID to use (default: a free one, 60-80)")
    parser.add_argument("--transmission", choices=TRANSMISSIONS, action="append",
                        help="only this transmission (repeatable; default both)")
    args = parser.parse_args(argv)
    wall0 = time.perf_counter()
    load_start = load_line()
    # This process talks DDS too: the same environment as the nodes, before rclpy starts.
    domain = isolate(BENCH_DOMAINS, domain=args.domain, probe=True)
    print(f"Dexter suite real-time factor benchmark: driver mode fast, ROS_DOMAIN_ID={domain}, "
          f"ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST, pid {os.getpid()}; {load_start}")
    print()
    floors = floor_section(1000 if args.quick else 3000)
    results = []
    for transmission in args.transmission or TRANSMISSIONS:
        print()
        result = run(transmission, args.quick, profile=not args.no_profile, commands=not args.no_command_observer,
                     keep_profiles=args.keep_profiles)
        results.append(result)
        moves_section(result)
        print()
        cycle_section(result, floors)
    print()
    passed = summary(results, floors, load_start)
    print(f"benchmark wall time {time.perf_counter() - wall0:.1f} s")
    return 0 if passed else 1


if __name__ == "__main__":
    sys.exit(main())
