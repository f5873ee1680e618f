"""Planner-only benchmark of Cartesian straight lines (dexter_planner.planning.plan_cartesian_move).

Seeded random lines: the start is the home pose or a random joint vector
(uniform inside 85 % of each joint's range; random starts whose elbow offset
``|v_e|`` is below 20 mm are left out, DESIGN.md, and so are starts within
25 mm of the maximum reach), the goal is the start pose plus a random offset
of 50-250 mm (uniform direction) and a rotation of 0-30 deg about a uniform
random axis; the goal elbow angle is the start's. One line in four is a
``move_arm_c7`` line with J0 moving by up to +-20 deg, the rest ``move_arm_c``.
All at velocity 1.0 (0.2 m/s peak, the largest spacing between IK samples).
The planner may refuse a line: the refusals are counted and grouped by reason.

For every accepted plan:

- max distance of FK(planned q) from the straight start-goal segment, at the
  100 Hz samples and densely between them (``SampledTrajectory``: the cubic
  Hermite through the samples that the controller follows, evaluated at
  ``--dense`` points per interval);
- max orientation error of FK(planned q) against the planned orientation
  (axis-angle interpolation of the same ``CartesianLine``) at the same
  instant, at the samples and densely;
- final pose error: FK of the last sample against the goal, mm and deg.

Targets: line deviation <= 0.05 mm and orientation error <= 0.01 deg (along
the path, dense; and at the final sample).
Timing: planning time per move and per IK sample (wall clock, medians), and
the process's CPU time per move beside it (less sensitive to other work on
the machine, whose load averages are printed with the figures).

Joint-spread experiment (false refusals): a random start as above (85 % of
each range, |v_e| >= 20 mm, not within 25 mm of the reach) and, as the goal,
the pose and elbow angle of the joint vector start + uniform(-spread,
+spread) on every joint (clipped to 85 % of each range: a goal the arm can
take); ``move_arm_c`` at velocity 1.0, ``--spread-cases`` = 60 cases for
each spread of 30 and 60 deg, seed ``--spread-seed`` = 7. Targets: >= 59/60
planned at 30 deg, >= 57/60 at 60 deg, every refusal naming its cause
(``joint limit reached`` / ``singular crossing`` / ``workspace exit at s =
...``). Printed: planned counts, each refusal's reason, the lines that
needed the bisection refinement or a self-motion sweep (samples inserted,
duration, peak joint speed and acceleration against the limits), planning
time per line.

Run: ``.venv/bin/python bench/bench_cartesian_line.py [--quick] [--count N] [--seed S] [--spread-only]``.
"""

import argparse
import math
import os
import re
import statistics
import sys
import time
from collections import Counter
from pathlib import Path

import numpy as np
from scipy.spatial.transform import Rotation

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from dexter_model import RobotModel  # noqa: E402
from dexter_model.pose import rotation_error  # noqa: E402
from dexter_planner.cartesian import CartesianLine  # noqa: E402
from dexter_planner.ik import IKSolver  # noqa: E402
from dexter_planner.planning import PlannerSettings, plan_cartesian_move  # noqa: E402
from dexter_model.trajectory import SampledTrajectory  # noqa: E402
from _report import segment_distance, table  # noqa: E402

LINE_TARGET_MM = 0.05
ORIENT_TARGET_DEG = 0.01
MIN_OFFSET_M = 0.020


def unit(rng):
    v = rng.normal(size=3)
    return v / np.linalg.norm(v)


def reason_pattern(reason):
    """Group refusals: the reason with numbers and positions removed."""
    text = reason.split(";")[0]
    text = re.sub(r"-?\d+(\.\d+)?", "#", text)
    text = re.sub(r"J#", "J*", text)
    return text[:110]


def make_lines(model, ik, count, seed):
    """``count`` candidate lines: (label, q_start, T_goal, elbow_goal, j0_goal, length_mm, angle_deg)."""
    rng = np.random.default_rng(seed)
    lo, hi = model.limits.lower, model.limits.upper
    mid, half = 0.5 * (lo + hi), 0.5 * (hi - lo)
    lines, skipped_start = [], Counter()
    while len(lines) < count:
        from_home = len(lines) % 2 == 0
        if from_home:
            q = model.home.copy()
        else:
            q = rng.uniform(mid - 0.85 * half, mid + 0.85 * half)
            _, _, offset = model.elbow(q)
            if offset < MIN_OFFSET_M:
                skipped_start["random start with |v_e| < 20 mm"] += 1
                continue
            if ik.wrist_distance(model.fk(q)) > ik.max_reach - 0.025:
                skipped_start["random start within 25 mm of the maximum reach"] += 1
                continue
        T0 = model.fk(q)
        length = rng.uniform(0.050, 0.250)
        angle = math.radians(rng.uniform(0.0, 30.0))
        T = T0.copy()
        T[:3, 3] += length * unit(rng)
        T[:3, :3] = Rotation.from_rotvec(angle * unit(rng)).as_matrix() @ T0[:3, :3]
        c7 = len(lines) % 4 == 3
        j0 = None
        if c7:
            j0 = float(np.clip(q[0] + math.radians(rng.uniform(-20.0, 20.0)), lo[0], hi[0]))
        lines.append(("c7" if c7 else "c", "home" if from_home else "random", q, T, model.elbow_angle(q), j0,
                      1000.0 * length, math.degrees(angle)))
    return lines, skipped_start


def evaluate(model, settings, plan, q_start, T_goal, velocity, dense):
    """Deviation figures of one accepted plan."""
    T0 = model.fk(q_start)
    p0, p1 = T0[:3, 3], T_goal[:3, 3]
    # The same line the planner built (time law before the kinematic scaling).
    scale = plan.time_scale
    line = CartesianLine(p0, T0[:3, :3], p1, T_goal[:3, :3], settings.max_cartesian_speed_m_s * velocity,
                         settings.max_angular_speed_rad_s * velocity, duration=plan.duration / scale)

    def figures(ts, Q):
        frames = [model.fk(q) for q in Q]
        P = np.array([T[:3, 3] for T in frames])
        dev = segment_distance(P, p0, p1)
        ref = line.sample_many(ts / scale)
        ori = np.array([np.linalg.norm(rotation_error(R, T[:3, :3])) for R, T in zip(ref.R, frames)])
        pos_t = np.linalg.norm(P - ref.p, axis=1)
        return 1000.0 * dev.max(), math.degrees(ori.max()), 1000.0 * pos_t.max()

    at_samples = figures(plan.times, plan.positions)
    traj = SampledTrajectory(plan.times, plan.positions, plan.velocities, plan.accelerations)
    u = np.arange(1, dense) / dense
    ts = (plan.times[:-1, None] + u[None, :] * np.diff(plan.times)[:, None]).ravel()
    Qd, _, _ = traj.sample_many(ts)
    between = figures(ts, Qd)
    T_end = model.fk(plan.positions[-1])
    final_mm = 1000.0 * float(np.linalg.norm(T_end[:3, 3] - p1))
    final_deg = math.degrees(float(np.linalg.norm(rotation_error(T_goal[:3, :3], T_end[:3, :3]))))
    return at_samples, between, final_mm, final_deg


SPREAD_TARGETS = {30.0: 59, 60.0: 57}


def spread_cases(model, ik, spread_deg, count, seed):
    """``count`` (q_start, q_goal) pairs of the joint-spread experiment (see the module docstring)."""
    rng = np.random.default_rng(seed)
    lo, hi = model.limits.lower, model.limits.upper
    mid, half = 0.5 * (lo + hi), 0.5 * (hi - lo)
    cases = []
    while len(cases) < count:
        q = rng.uniform(mid - 0.85 * half, mid + 0.85 * half)
        if model.elbow(q)[2] < MIN_OFFSET_M or ik.wrist_distance(model.fk(q)) > ik.max_reach - 0.025:
            continue
        goal = np.clip(q + np.radians(rng.uniform(-spread_deg, spread_deg, model.n)), mid - 0.85 * half,
                       mid + 0.85 * half)
        cases.append((q, goal))
    return cases


def spread_experiment(model, ik, settings, count, seed):
    """Plan the joint-spread lines and print counts, refusals and timing; True when the targets hold."""
    ok_all = True
    print(f"== joint-spread lines: random start, goal = pose of start + U(+-spread) per joint, {count} cases per "
          f"spread, seed {seed}, move_arm_c at velocity 1.0 ({load_text()}) ==")
    for spread, target in SPREAD_TARGETS.items():
        planned, refused, refined, times = 0, [], [], []
        for i, (q, goal) in enumerate(spread_cases(model, ik, spread, count, seed)):
            started = time.perf_counter()
            plan = plan_cartesian_move(model, ik, q, model.fk(goal), model.elbow_angle(goal), 1.0, settings=settings)
            times.append(time.perf_counter() - started)
            if not plan.success:
                refused.append((i, plan))
                continue
            planned += 1
            if "inserted" in plan.summary or "self-motion" in plan.summary:
                v = float((np.abs(plan.velocities).max(axis=0) / model.limits.velocity).max())
                a = float((np.abs(plan.accelerations).max(axis=0) / model.limits.acceleration).max())
                refined.append((i, plan, v, a))
        verdict = "PASS" if planned >= target else "FAIL"
        ok_all &= planned >= target
        print(f"+-{spread:.0f} deg: planned {planned}/{count} (target >= {target}) {verdict}; planning time per line "
              f"median {1000 * statistics.median(times):.0f} ms, p90 {1000 * pct(times, 90):.0f} ms, "
              f"max {1000 * max(times):.0f} ms")
        causes = Counter(p.path_fault.value if p.path_fault else (p.ik_failure.name if p.ik_failure else "other")
                         for _, p in refused)
        if causes:
            print("  refusals by cause: " + "; ".join(f"{v} {k}" for k, v in causes.most_common()))
        for i, plan in refused:
            print(f"  case {i}: {plan.reason}")
        for i, plan, v, a in refined:
            how = "self-motion sweep" if "self-motion" in plan.summary else "refinement"
            print(f"  case {i} planned with {how}: {plan.summary}; peak joint speed {v:.3f}, "
                  f"acceleration {a:.3f} of the limits")
    print()
    return ok_all


def load_text():
    """The machine's load averages over 1, 5 and 15 min and its CPU count, for the figures' context."""
    one, five, fifteen = os.getloadavg()
    return f"machine load {one:.2f} / {five:.2f} / {fifteen:.2f} (1 / 5 / 15 min) on {os.cpu_count()} CPUs"


def fmt(v, d):
    return "-" if v is None or (isinstance(v, float) and math.isnan(v)) else f"{v:.{d}f}"


def pct(values, p):
    return float(np.percentile(values, p)) if len(values) else math.nan


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--quick", action="store_true", help="20 lines instead of 100")
    parser.add_argument("--count", type=int, default=None, help="candidate lines (default 100, quick 20)")
    parser.add_argument("--seed", type=int, default=7)
    parser.add_argument("--dense", type=int, default=20, help="evaluation points per 10 ms interval")
    parser.add_argument("--velocity", type=float, default=1.0)
    parser.add_argument("--rows", type=int, default=None, help="per-line rows printed (default all)")
    parser.add_argument("--spread-cases", type=int, default=60, help="cases per spread (0: skip the experiment)")
    parser.add_argument("--spread-seed", type=int, default=7)
    parser.add_argument("--spread-only", action="store_true", help="only the joint-spread experiment")
    args = parser.parse_args(argv)
    count = args.count or (20 if args.quick else 100)
    wall0 = time.perf_counter()

    model = RobotModel.from_yaml("dexter")
    started = time.perf_counter()
    ik = IKSolver(model)
    ik_build = time.perf_counter() - started
    settings = PlannerSettings.from_config(model.config)
    if args.spread_cases:
        spread_experiment(model, ik, settings, args.spread_cases, args.spread_seed)
    if args.spread_only:
        return 0
    lines, skipped = make_lines(model, ik, count, args.seed)

    results, refusals = [], []
    load_before = load_text()
    for kind, origin, q, T, elbow, j0, length, angle in lines:
        t, cpu = time.perf_counter(), time.process_time()
        plan = plan_cartesian_move(model, ik, q, T, elbow, args.velocity, j0_goal=j0, settings=settings)
        elapsed, cpu = time.perf_counter() - t, time.process_time() - cpu
        if not plan.success:
            refusals.append(dict(kind=kind, origin=origin, length=length, angle=angle, reason=plan.reason,
                                 ik_failure=plan.ik_failure, time=elapsed, cpu=cpu))
            continue
        samples, between, final_mm, final_deg = evaluate(model, settings, plan, q, T, args.velocity, args.dense)
        results.append(dict(kind=kind, origin=origin, length=length, angle=angle, samples=plan.times.size,
                            duration=plan.duration, scale=plan.time_scale, time=elapsed, cpu=cpu,
                            per_sample=elapsed / plan.times.size, dev_s=samples[0], ori_s=samples[1],
                            dev_d=between[0], ori_d=between[1], path_s=samples[2], path_d=between[2],
                            final_mm=final_mm, final_deg=final_deg))

    print(f"Dexter Cartesian line planner benchmark: {len(lines)} seeded random lines (seed {args.seed}), "
          f"velocity {args.velocity} ({1000 * settings.max_cartesian_speed_m_s * args.velocity:.0f} mm/s peak), "
          f"IK every {1000 * settings.sample_period_s:.0f} ms, dense check at {args.dense} points per interval; "
          f"IKSolver built once in {ik_build:.2f} s")
    if skipped:
        print("random starts left out before planning: " + "; ".join(f"{v} {k}" for k, v in skipped.items()))
    print(f"accepted {len(results)}, refused {len(refusals)} "
          f"(move_arm_c: {sum(r['kind'] == 'c' for r in refusals)}/{sum(l[0] == 'c' for l in lines)}, "
          f"move_arm_c7: {sum(r['kind'] == 'c7' for r in refusals)}/{sum(l[0] == 'c7' for l in lines)})")
    print()
    if refusals:
        print("== refusals by reason ==")
        groups = Counter((r["ik_failure"].name if r["ik_failure"] else "-", reason_pattern(r["reason"]))
                         for r in refusals)
        print(table(["count", "IK failure", "reason (numbers as #)"],
                    [[v, kind, text] for (kind, text), v in groups.most_common()], "rll"))
        print("examples:")
        seen = set()
        for r in refusals:
            cat = reason_pattern(r["reason"])
            if cat in seen:
                continue
            seen.add(cat)
            print(f"  [{r['kind']}, {r['origin']} start, {r['length']:.0f} mm, {r['angle']:.1f} deg] {r['reason']}")
        print()

    rows = []
    shown = results if args.rows is None else results[:args.rows]
    for i, r in enumerate(shown):
        rows.append([i + 1, r["kind"], r["origin"], fmt(r["length"], 0), fmt(r["angle"], 1), r["samples"],
                     fmt(r["scale"], 2), fmt(r["dev_s"], 5), fmt(r["dev_d"], 5), fmt(r["ori_s"], 5),
                     fmt(r["ori_d"], 5), fmt(r["path_d"], 4), fmt(r["final_mm"], 5), fmt(r["final_deg"], 6),
                     fmt(1000 * r["time"], 1)])
    print("== accepted lines ==")
    print(table(["#", "type", "start", "mm", "deg", "samples", "scale", "dev@samples mm", "dev dense mm",
                 "ori@samples deg", "ori dense deg", "path err dense mm", "final mm", "final deg", "plan ms"],
                rows, "lll" + "r" * 12))
    print("(dev = distance from the straight segment; ori = orientation error against the planned orientation "
          "at the same instant; path err = position error against the planned point at the same instant, "
          "along-path timing included)")
    print()

    def stat_row(name, key, digits, target=None):
        values = [r[key] for r in results]
        worst = max(values) if values else math.nan
        verdict = "" if target is None else ("PASS" if worst <= target else "FAIL")
        return [name, fmt(statistics.median(values), digits) if values else "-", fmt(pct(values, 95), digits),
                fmt(worst, digits), "-" if target is None else f"<= {target}", verdict]

    print(f"== summary over the {len(results)} accepted lines ==")
    print(table(["figure", "median", "p95", "max", "target", "verdict"], [
        stat_row("line deviation at the 100 Hz samples, mm", "dev_s", 5, LINE_TARGET_MM),
        stat_row("line deviation, dense (Hermite between samples), mm", "dev_d", 5, LINE_TARGET_MM),
        stat_row("orientation error at the samples, deg", "ori_s", 5, ORIENT_TARGET_DEG),
        stat_row("orientation error, dense, deg", "ori_d", 5, ORIENT_TARGET_DEG),
        stat_row("path error at the same instant, dense, mm", "path_d", 4),
        stat_row("final position error, mm", "final_mm", 6, LINE_TARGET_MM),
        stat_row("final orientation error, deg", "final_deg", 6, ORIENT_TARGET_DEG),
    ]))
    print()
    times = [r["time"] for r in results]
    per = [r["per_sample"] for r in results]
    rtimes = [r["time"] for r in refusals]
    cpus, rcpus = [r["cpu"] for r in results], [r["cpu"] for r in refusals]
    print(f"== planning time (wall clock; {load_before} before the planning, {load_text()} after) ==")
    print(table(["figure", "median", "p90", "max", "count"], [
        ["plan per accepted move, ms", fmt(1000 * statistics.median(times), 1), fmt(1000 * pct(times, 90), 1),
         fmt(1000 * max(times), 1), len(times)],
        ["plan per IK sample (accepted), ms", fmt(1000 * statistics.median(per), 3), fmt(1000 * pct(per, 90), 3),
         fmt(1000 * max(per), 3), sum(r["samples"] for r in results)],
        ["plan per refused move, ms", fmt(1000 * statistics.median(rtimes), 1) if rtimes else "-",
         fmt(1000 * pct(rtimes, 90), 1) if rtimes else "-", fmt(1000 * max(rtimes), 1) if rtimes else "-",
         len(rtimes)],
        ["CPU per accepted move, ms", fmt(1000 * statistics.median(cpus), 1), fmt(1000 * pct(cpus, 90), 1),
         fmt(1000 * max(cpus), 1), len(cpus)],
        ["CPU per refused move, ms", fmt(1000 * statistics.median(rcpus), 1) if rcpus else "-",
         fmt(1000 * pct(rcpus, 90), 1) if rcpus else "-", fmt(1000 * max(rcpus), 1) if rcpus else "-",
         len(rcpus)],
    ]))
    print(f"\nbenchmark wall time {time.perf_counter() - wall0:.1f} s")
    return 0


if __name__ == "__main__":
    sys.exit(main())
