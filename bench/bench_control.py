"""Closed-loop control benchmark: the driver core and the tracker without ROS (dexter_testing/closed_loop.py).

For each controller mode (pd_gravity, computed_torque, pid_only), with and
without the 2 kg payload (controller model knows it; for pd_gravity also the
case where it does not), over a fixed set of moves from the home pose at
velocity 1.0 and 0.5:

- joint moves (``move_arm_q``) and Cartesian moves (``move_arm_c`` straight
  lines of 100-200 mm with and without rotation; ``move_arm_c7`` with J0
  moving 15 deg);
- RMS (worst joint) and max joint tracking error, reference minus the
  encoder reading, deg, at the controller ticks during the motion;
- final position (mm) and orientation (deg) error of the encoder
  end-effector pose (FK of the driver's encoder reading) against the goal,
  0.5 s of sim time after the motion ended (terminal status), the arm held;
- Cartesian moves: max distance of the encoder end effector from the straight
  start-goal segment, mm, over the motion and the 0.5 s hold;
- achieved duration (start to SUCCEEDED, sim s) against the planned one;
- repeatability: 10 returns to one pose, alternately from two other poses
  (joint moves at velocity 1.0): max distance of the final encoder positions
  from their mean, mm.

The arm is the driver's default, the cable-driven Dexter: the figures are in
encoder space, what the driver reports (bench_fidelity.py measures the true
arm's sag, friction band and ringing).

Targets: final error <= 0.05 mm; repeatability <= +-0.02 mm; straight-line
deviation <= 0.5 mm at 0.2 m/s (velocity 1.0; the 0.5 rows are judged
against the same figure).

Every move starts from a freshly constructed arm at home (so the plans are
made once, with one IKSolver, and shared by every mode); runs are spread over
``--jobs`` processes. Results are deterministic.

Run: ``.venv/bin/python bench/bench_control.py [--quick] [--jobs N]``.
"""

import argparse
import math
import multiprocessing
import os
import statistics
import sys
import time
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))
sys.path.insert(0, str(HERE.parent))

import dexter_testing.closed_loop as cl  # noqa: E402
from dexter_model.pose import rotation_error  # noqa: E402
from _report import segment_distance, table  # noqa: E402

FINAL_TARGET_MM = 0.05
REPEAT_TARGET_MM = 0.02
LINE_TARGET_MM = 0.5
SETTLE_S = 0.5
ELBOW_DEG = 90.0  # the home elbow angle; every Cartesian goal keeps it

# (label, mode, payload simulated, controller model knows the payload)
COMBOS = [
    ("pd_gravity", "pd_gravity", False, False),
    ("computed_torque", "computed_torque", False, False),
    ("pid_only", "pid_only", False, False),
    ("pd_gravity +2kg known", "pd_gravity", True, True),
    ("computed_torque +2kg known", "computed_torque", True, True),
    ("pid_only +2kg", "pid_only", True, True),
    ("pd_gravity +2kg UNKNOWN", "pd_gravity", True, False),
]

# Joint goals in deg (from home [0, 0, 60, 0, 60, 0, 45, 0]).
JOINT_MOVES = [
    ("q ref [90 30 -40 60 10 45 -30 20]", [90, 30, -40, 60, 10, 45, -30, 20]),
    ("q [-60 -20 30 -45 80 -30 60 -40]", [-60, -20, 30, -45, 80, -30, 60, -40]),
    ("q small +5 each", [5, 5, 65, 5, 65, 5, 50, 5]),
    ("q wrist only [0 0 60 0 20 60 -30 90]", [0, 0, 60, 0, 20, 60, -30, 90]),
]
# Cartesian goals: offset of the home pose (mm, base frame), rotation vector (deg, base frame), J0 (deg, c7).
CART_MOVES = [
    ("c  +150 x", [150, 0, 0], [0, 0, 0], None),
    ("c  197 mm diagonal", [-120, -100, -120], [0, 0, 0], None),
    ("c  176 mm + 20 deg", [-100, 80, 120], [0, 0, 20], None),
    ("c  150 z + 23 deg", [0, 0, 150], [15, -10, 15], None),
    ("c7 128 mm, J0 -15", [-100, 0, 80], [0, 0, 0], -15.0),
    ("c7 128 mm + 14 deg, J0 +15", [0, 100, -80], [10, 0, 10], 15.0),
]
QUICK_JOINT = [0, 2]
QUICK_CART = [0, 2, 5]

# Repeatability: target pose and the two poses it is approached from (deg).
REPEAT_TARGET = [20, 25, 50, 30, 45, -20, 35, 10]
REPEAT_FROM = ([-10, 10, 70, -20, 60, 15, 50, -15], [35, 40, 30, 45, 30, -40, 20, 30])


def goal_transform(T_home, offset_mm, rotvec_deg):
    from scipy.spatial.transform import Rotation

    T = T_home.copy()
    T[:3, 3] += np.asarray(offset_mm, dtype=float) / 1000.0
    T[:3, :3] = Rotation.from_rotvec(np.radians(rotvec_deg)).as_matrix() @ T_home[:3, :3]
    return T


# --- worker side -----------------------------------------------------------------


def run_one(job):
    """One (combo, move, velocity) run on a fresh arm; returns a dict of figures."""
    (label, mode, payload, knows), name, kind, velocity, move = job
    setup = cl.make_setup(mode, payload=payload, controller_knows_payload=knows)
    try:
        start = setup.core.measurement().position
        if not np.allclose(start, move.plan.positions[0], atol=1e-12):
            raise RuntimeError("fresh arm does not start where the shared plan starts")
        wall = time.perf_counter()
        trace = cl.run_move(setup, move, settle_s=SETTLE_S)
        wall = time.perf_counter() - wall
        model = setup.model
        err = np.degrees(trace.ref_positions - trace.ref_encoder)
        rms = float(np.sqrt((err ** 2).mean(axis=0)).max()) if err.size else math.nan
        j_max = int(np.unravel_index(np.abs(err).argmax(), err.shape)[1]) if err.size else -1
        emax = float(np.abs(err).max()) if err.size else math.nan
        T = model.fk(trace.final_q_encoder)
        pos_mm = 1000.0 * float(np.linalg.norm(T[:3, 3] - move.goal_T[:3, 3]))
        ori_deg = math.degrees(float(np.linalg.norm(rotation_error(move.goal_T[:3, :3], T[:3, :3]))))
        line = math.nan
        if move.cartesian:
            q_all = np.vstack([trace.q_encoder, trace.settle_q_encoder])
            pts = np.array([model.fk(q)[:3, 3] for q in q_all])
            a = model.fk(move.plan.positions[0])[:3, 3]
            line = 1000.0 * float(segment_distance(pts, a, move.goal_T[:3, 3]).max())
        sim_s = trace.times[-1] - trace.times[0] + SETTLE_S
        return dict(combo=label, move=name, kind=kind, velocity=velocity, state=trace.state_name,
                    message=trace.status.message if trace.status else "no status", rms=rms, emax=emax,
                    j_max=j_max, pos_mm=pos_mm, ori_deg=ori_deg, line_mm=line, planned=trace.planned_duration,
                    achieved=trace.achieved_duration, wall=wall, sim=sim_s, refused=trace.refused_commands,
                    trips=trace.watchdog_trips)
    finally:
        setup.close()


def run_repeat(job):
    """Repeatability series for one combo: returns the final encoder positions (mm) and orientations."""
    (label, mode, payload, knows), returns = job
    setup = cl.make_setup(mode, payload=payload, controller_knows_payload=knows)
    model = setup.model
    finals, failures, wall = [], [], time.perf_counter()
    sim0 = setup.core.time
    try:
        target = model.from_user(REPEAT_TARGET)
        for i in range(returns):
            other = model.from_user(REPEAT_FROM[i % 2])
            for goal, measured in ((other, False), (target, True)):
                move = cl.plan_joint(setup, goal, 1.0)
                if not move.success:
                    raise RuntimeError(move.reason)
                trace = cl.run_move(setup, move, settle_s=SETTLE_S)
                if not trace.succeeded:
                    failures.append(f"return {i + 1}: {trace.state_name}: {trace.status.message}")
                if measured:
                    finals.append(model.fk(trace.final_q_encoder))
    finally:
        wall = time.perf_counter() - wall
        sim = setup.core.time - sim0
        setup.close()
    P = np.array([T[:3, 3] for T in finals]) * 1000.0
    mean = P.mean(axis=0)
    spread = float(np.linalg.norm(P - mean, axis=1).max())
    T_goal = model.fk(model.from_user(REPEAT_TARGET))
    offset = float(np.linalg.norm(mean - 1000.0 * T_goal[:3, 3]))
    R0 = finals[0][:3, :3]
    rot = [math.degrees(float(np.linalg.norm(rotation_error(T[:3, :3], R0)))) for T in finals]
    return dict(combo=label, returns=len(finals), spread_mm=spread, mean_offset_mm=offset,
                ori_spread_deg=max(rot), failures=failures, wall=wall, sim=sim)


# --- main -----------------------------------------------------------------------


def plan_moves(quick):
    """Every (move, velocity) planned once from the fresh home measurement, with one IKSolver."""
    from dexter_planner.ik import IKSolver

    setup = cl.make_setup("pd_gravity")
    try:
        model = setup.model
        started = time.perf_counter()
        ik = IKSolver(model)
        ik_build = time.perf_counter() - started
        T_home = model.fk(setup.core.measurement().position)
        velocities = [1.0] if quick else [1.0, 0.5]
        joint = [JOINT_MOVES[i] for i in QUICK_JOINT] if quick else JOINT_MOVES
        cart = [CART_MOVES[i] for i in QUICK_CART] if quick else CART_MOVES
        planned, refused = [], []
        for velocity in velocities:
            for name, q_deg in joint:
                move = cl.plan_joint(setup, model.from_user(q_deg), velocity)
                (planned if move.success else refused).append((name, "q", velocity, move))
            for name, offset, rotvec, j0 in cart:
                T = goal_transform(T_home, offset, rotvec)
                move = cl.plan_cartesian(setup, ik, T, math.radians(ELBOW_DEG), velocity,
                                         j0_goal=None if j0 is None else math.radians(j0))
                (planned if move.success else refused).append((name, "c7" if j0 is not None else "c",
                                                               velocity, move))
        return planned, refused, ik_build
    finally:
        setup.close()


def fmt(v, digits):
    return "-" if v is None or (isinstance(v, float) and math.isnan(v)) else f"{v:.{digits}f}"


def verdict(ok):
    return "PASS" if ok else "FAIL"


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--quick", action="store_true", help="velocity 1.0 only, fewer moves, 5 returns")
    parser.add_argument("--jobs", type=int, default=min(2, os.cpu_count() or 1), help="worker processes")
    args = parser.parse_args(argv)
    returns = 5 if args.quick else 10
    wall0 = time.perf_counter()

    planned, refused, ik_build = plan_moves(args.quick)
    print(f"Dexter closed-loop control benchmark ({'quick' if args.quick else 'full'}; "
          f"250 Hz tracker over the 1 kHz servo, lockstep as in fast mode; IKSolver built once in {ik_build:.2f} s)")
    print(f"{len(planned)} planned moves" + (f", {len(refused)} refused by the planner:" if refused else ""))
    for name, kind, velocity, move in refused:
        print(f"  REFUSED {name} @ {velocity}: {move.reason}")
    print()

    jobs = [(combo, name, kind, velocity, move) for combo in COMBOS for name, kind, velocity, move in planned]
    rjobs = [(combo, returns) for combo in COMBOS]
    if args.jobs > 1:
        ctx = multiprocessing.get_context("spawn")
        with ctx.Pool(args.jobs) as pool:
            rep_async = pool.map_async(run_repeat, rjobs, chunksize=1)
            results = pool.map(run_one, jobs, chunksize=1)
            repeats = rep_async.get()
    else:
        results = [run_one(j) for j in jobs]
        repeats = [run_repeat(j) for j in rjobs]

    headers = ["move", "vel", "status", "RMS err deg", "max err deg (joint)", "final mm", "final deg",
               "line dev mm", "planned s", "achieved s", "ratio", "final<=0.05mm", "line<=0.5mm"]
    for label, *_ in COMBOS:
        rows = []
        for r in (r for r in results if r["combo"] == label):
            ok_final = r["state"] == "SUCCEEDED" and r["pos_mm"] <= FINAL_TARGET_MM
            line_v = "-" if math.isnan(r["line_mm"]) else verdict(r["line_mm"] <= LINE_TARGET_MM)
            rows.append([r["move"], f"{r['velocity']:.1f}", r["state"], fmt(r["rms"], 4),
                         f"{fmt(r['emax'], 4)} (J{r['j_max']})", fmt(r["pos_mm"], 4), fmt(r["ori_deg"], 4),
                         fmt(r["line_mm"], 3), fmt(r["planned"], 3), fmt(r["achieved"], 3),
                         fmt(r["achieved"] / r["planned"], 3), verdict(ok_final), line_v])
        print(f"== {label} ==")
        print(table(headers, rows, "lrl" + "r" * (len(headers) - 3)))
        for r in (r for r in results if r["combo"] == label):
            if r["state"] != "SUCCEEDED" or r["refused"] or r["trips"]:
                print(f"  ! {r['move']} @ {r['velocity']}: {r['state']}: {r['message']} "
                      f"(refused commands {r['refused']}, watchdog trips {r['trips']})")
        print()

    print("== summary per configuration (worst case over its moves) ==")
    rows = []
    for label, *_ in COMBOS:
        rs = [r for r in results if r["combo"] == label]
        cart = [r for r in rs if r["kind"] != "q"]
        fast_cart = [r for r in cart if r["velocity"] == 1.0]
        ok_final = sum(r["state"] == "SUCCEEDED" and r["pos_mm"] <= FINAL_TARGET_MM for r in rs)
        ok_line = sum(r["line_mm"] <= LINE_TARGET_MM for r in cart)
        rows.append([label, f"{sum(r['state'] == 'SUCCEEDED' for r in rs)}/{len(rs)}",
                     fmt(max(r["rms"] for r in rs), 4), fmt(max(r["emax"] for r in rs), 4),
                     fmt(max(r["pos_mm"] for r in rs), 4), fmt(max(r["ori_deg"] for r in rs), 4),
                     fmt(max((r["line_mm"] for r in fast_cart), default=math.nan), 3),
                     fmt(statistics.median(r["achieved"] / r["planned"] for r in rs), 3),
                     fmt(max(r["achieved"] - r["planned"] for r in rs), 3),
                     f"{ok_final}/{len(rs)} {verdict(ok_final == len(rs))}",
                     f"{ok_line}/{len(cart)} {verdict(ok_line == len(cart))}"])
    print(table(["configuration", "succeeded", "RMS err deg", "max err deg", "final mm", "final deg",
                 "line mm @0.2m/s", "median ach/plan", "max extra s", "final<=0.05mm", "line<=0.5mm"], rows))
    print()

    print(f"== repeatability: {returns} returns to {REPEAT_TARGET} deg, alternately from "
          f"{REPEAT_FROM[0]} and {REPEAT_FROM[1]} (velocity 1.0, measured {SETTLE_S} s after each move) ==")
    rows = []
    for r in repeats:
        rows.append([r["combo"], r["returns"], fmt(r["spread_mm"], 5), fmt(r["mean_offset_mm"], 5),
                     fmt(r["ori_spread_deg"], 5), len(r["failures"]),
                     verdict(r["spread_mm"] <= REPEAT_TARGET_MM and not r["failures"])])
    print(table(["configuration", "returns", "spread mm (max |p - mean|)", "mean vs goal mm",
                 "orient spread deg", "failed moves", "spread<=0.02mm"], rows))
    for r in repeats:
        for f in r["failures"]:
            print(f"  ! {r['combo']}: {f}")
    print()

    walls = [r["wall"] / r["sim"] for r in results]
    print(f"closed loop without ROS: median {statistics.median(walls) * 1000:.0f} ms wall per sim second "
          f"(real-time factor {1.0 / statistics.median(walls):.1f}x per process, median over {len(walls)} runs); "
          f"benchmark wall time {time.perf_counter() - wall0:.1f} s with {args.jobs} job(s)")
    all_final = all(r["state"] == "SUCCEEDED" and r["pos_mm"] <= FINAL_TARGET_MM for r in results)
    all_line = all(r["line_mm"] <= LINE_TARGET_MM for r in results if r["kind"] != "q")
    all_rep = all(r["spread_mm"] <= REPEAT_TARGET_MM and not r["failures"] for r in repeats)
    print()
    print(table(["target", "worst", "verdict"], [
        [f"final position error <= {FINAL_TARGET_MM} mm (every run, SUCCEEDED)",
         fmt(max(r["pos_mm"] for r in results), 4), verdict(all_final)],
        [f"repeatability <= +-{REPEAT_TARGET_MM} mm", fmt(max(r["spread_mm"] for r in repeats), 5),
         verdict(all_rep)],
        [f"straight-line deviation <= {LINE_TARGET_MM} mm at 0.2 m/s (velocity 1.0)",
         fmt(max((r["line_mm"] for r in results if r["kind"] != "q" and r["velocity"] == 1.0),
                 default=math.nan), 3),
         verdict(all(r["line_mm"] <= LINE_TARGET_MM for r in results
                     if r["kind"] != "q" and r["velocity"] == 1.0))],
        [f"straight-line deviation <= {LINE_TARGET_MM} mm (all velocities)",
         fmt(max((r["line_mm"] for r in results if r["kind"] != "q"), default=math.nan), 3), verdict(all_line)],
    ], "lrr"))
    return 0


if __name__ == "__main__":
    sys.exit(main())
