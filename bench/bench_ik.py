"""Benchmark of the Dexter inverse kinematics (dexter_planner.ik) against ikpy.

Poses reachable by construction: FK of uniform random joint vectors inside the
joint limits (seeded). Three tasks:

- ``move_arm_c``  pose + elbow angle on the 8 joints (1 redundant DOF);
- ``pose only``   pose on the 8 joints (2 redundant DOF);
- ``move_arm_c7`` pose + elbow angle on J1..J7, J0 fixed to the sampled value.

For the two elbow tasks the samples whose elbow offset ``|v_e|`` is below
20 mm are left out (the elbow angle is ill-conditioned there, DESIGN.md); the
table says how many.

Starts:

- cold: no start configuration (the solver picks it: seed library, then
  random restarts); "cold, home" also turns the seed library off (home pose,
  then random restarts), for comparison;
- warm: from the true joint vector moved as by one step of a path sampled at
  100 Hz at 0.2 m/s: ``q0 = q + s u`` with ``u`` a random joint direction
  (J0 kept for move_arm_c7) and ``s`` such that the end effector moves by
  2 mm or turns by 1 deg, or the elbow turns by 1 deg, whichever comes
  first (to first order).

A solution counts as a success when the solver says so *and* an independent
check with the numpy model (``RobotModel.fk`` / ``elbow``) confirms the
tolerances (0.001 mm, 0.001 deg, 0.001 deg; J0 bit-exact for move_arm_c7) and
the joint limits.

ikpy (``scipy.optimize.least_squares`` on a chain built from the same DH
table, full orientation target) has no elbow task: it runs the pose-only
task, cold from the home pose and warm from the same start vectors, on the
first ``--ikpy-count`` poses, and is judged with the same tolerances.

Usage::

    .venv/bin/python bench/bench_ik.py [--count 10000] [--seed 1] [--ikpy-count 1000] [--no-ikpy]

Timing is wall-clock per call (``time.perf_counter``) on whatever else the
machine is running; quote medians.
"""

from __future__ import annotations

import argparse
import math
import os
import platform
import sys
import time
import warnings
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from dexter_model import RobotModel  # noqa: E402
from dexter_model.pose import rotation_error, wrap_angle  # noqa: E402
from dexter_planner.ik import IKSolver  # noqa: E402

MIN_OFFSET = 0.020  # m: elbow-task samples with |v_e| below this are left out
STEP_POSITION = 0.002  # m per path step (0.2 m/s at 100 Hz)
STEP_ROTATION = math.radians(1.0)
STEP_ELBOW = math.radians(1.0)

TASKS = [
    ("move_arm_c", "pose + elbow, 8 joints", True, False),
    ("pose only", "pose, 8 joints", False, False),
    ("move_arm_c7", "pose + elbow, J0 fixed", True, True),
]


def make_samples(model, count, seed):
    """Joint vectors, goal transforms, elbow angles and offsets, and warm starts."""
    rng = np.random.default_rng(seed)
    Q = rng.uniform(model.limits.lower, model.limits.upper, size=(count, model.n))
    samples = []
    for q in Q:
        T = model.fk(q)
        angle, grad, offset = model.elbow(q)
        J = model.jacobian(q)
        starts = {}
        for name, has_elbow, j0_fixed in (("move_arm_c", True, False), ("pose only", False, False),
                                          ("move_arm_c7", True, True)):
            u = rng.normal(size=model.n)
            if j0_fixed:
                u[0] = 0.0
            u /= np.linalg.norm(u)
            # scale the joint direction so that the end effector moves 2 mm or turns 1 deg
            # (or the elbow turns 1 deg), whichever comes first: one path step
            limits = [np.linalg.norm(J[:3] @ u) / STEP_POSITION, np.linalg.norm(J[3:] @ u) / STEP_ROTATION]
            if has_elbow:
                limits.append(abs(grad @ u) / STEP_ELBOW)
            starts[name] = np.clip(q + u / max(limits), model.limits.lower, model.limits.upper)
        samples.append({"q": q, "T": T, "elbow": angle, "offset": offset, "warm": starts})
    return samples


def verify(model, sample, q, has_elbow, j0_fixed, tolerances):
    """Independent check of a solution with the numpy model."""
    tol_p, tol_o, tol_e = tolerances
    if q is None or not np.all(np.isfinite(q)) or not model.within_limits(q):
        return False
    if j0_fixed and q[0] != sample["q"][0]:
        return False
    T = model.fk(q)
    if np.linalg.norm(T[:3, 3] - sample["T"][:3, 3]) > tol_p * (1 + 1e-6):
        return False
    if np.linalg.norm(rotation_error(sample["T"][:3, :3], T[:3, :3])) > tol_o * (1 + 1e-6):
        return False
    if has_elbow:
        d = wrap_angle(sample["elbow"] - model.elbow_angle(q))
        if abs(d) > tol_e * (1 + 1e-6):
            return False
    return True


def run_ours(model, solver, samples, task, start):
    """Per-sample (success, time s, iterations, restarts) for one task and start kind."""
    name, _, has_elbow, j0_fixed = TASKS[[t[0] for t in TASKS].index(task)]
    tolerances = (solver.position_tolerance, solver.orientation_tolerance, solver.elbow_tolerance)
    clock = time.perf_counter
    solve = solver.solve
    # time the solves back to back (as a planner solving path points), check them afterwards
    timed = []
    for s in samples:
        if has_elbow and s["offset"] < MIN_OFFSET:
            continue
        elbow = s["elbow"] if has_elbow else None
        j0 = float(s["q"][0]) if j0_fixed else None
        q0 = s["warm"][name] if start == "warm" else None
        T = s["T"]
        t0 = clock()
        sol = solve(T, elbow=elbow, q0=q0, j0=j0)
        timed.append((s, sol, clock() - t0))
    return [(sol.success and verify(model, s, sol.q, has_elbow, j0_fixed, tolerances), dt, sol.iterations,
             sol.restarts) for s, sol, dt in timed]


def ikpy_chain(model):
    """An ikpy chain of the DH table: joint i rotates about z after the fixed part of row i-1."""
    from ikpy.chain import Chain
    from ikpy.link import OriginLink, URDFLink

    links = [OriginLink()]
    for i in range(model.n):
        a, d, alpha = (model.a[i - 1], model.d[i - 1], model.alpha[i - 1]) if i else (0.0, 0.0, 0.0)
        links.append(URDFLink(
            name=model.joint_names[i],
            origin_translation=[a, 0.0, d],
            origin_orientation=[alpha, 0.0, 0.0],
            rotation=[0.0, 0.0, 1.0],
            bounds=(float(model.limits.lower[i]), float(model.limits.upper[i])),
        ))
    links.append(URDFLink(name="tool", origin_translation=[model.a[-1], 0.0, model.d[-1]],
                          origin_orientation=[model.alpha[-1], 0.0, 0.0], joint_type="fixed"))
    chain = Chain(links, active_links_mask=[False] + [True] * model.n + [False])
    # the chain must be the model
    q = np.radians([10, -20, 30, 40, -50, 60, -70, 80])
    assert np.allclose(chain.forward_kinematics(np.concatenate([[0.0], q, [0.0]])), model.fk(q), atol=1e-12)
    return chain


def run_ikpy(model, chain, samples, start, count, tolerances):
    rows = []
    home = np.concatenate([[0.0], model.home, [0.0]])
    clock = time.perf_counter
    for s in samples[:count]:
        init = np.concatenate([[0.0], s["warm"]["pose only"], [0.0]]) if start == "warm" else home
        t0 = clock()
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            full = chain.inverse_kinematics_frame(s["T"], initial_position=init, orientation_mode="all")
        dt = clock() - t0
        q = np.asarray(full[1:-1], dtype=float)
        rows.append((verify(model, s, q, False, False, tolerances), dt, 0, 0))
    return rows


def summary(rows):
    ok = np.array([r[0] for r in rows], dtype=bool)
    t = np.array([r[1] for r in rows]) * 1000.0
    it = np.array([r[2] for r in rows])
    rs = np.array([r[3] for r in rows])
    return {
        "n": len(rows),
        "success": 100.0 * ok.mean() if len(rows) else math.nan,
        "median": float(np.median(t)) if len(rows) else math.nan,
        "p99": float(np.percentile(t, 99)) if len(rows) else math.nan,
        "iterations": float(np.median(it)) if len(rows) else math.nan,
        "restarted": 100.0 * float(np.mean(rs > 0)) if len(rows) else math.nan,
        "failures": int((~ok).sum()),
    }


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--count", type=int, default=10000, help="number of random poses (default 10000)")
    parser.add_argument("--seed", type=int, default=1, help="seed of the random joint vectors (default 1)")
    parser.add_argument("--ikpy-count", type=int, default=1000,
                        help="how many of the same poses ikpy solves, per start (default 1000; it takes ~20 ms each)")
    parser.add_argument("--no-ikpy", action="store_true", help="skip ikpy")
    parser.add_argument("--no-home", action="store_true", help="skip the 'cold, home' rows (seed library off)")
    parser.add_argument("--quick", action="store_true", help="shorter run: 1000 poses, 200 for ikpy")
    args = parser.parse_args(argv)
    if args.quick:
        args.count, args.ikpy_count = min(args.count, 1000), min(args.ikpy_count, 200)
    os.environ.setdefault("ROS_AUTOMATIC_DISCOVERY_RANGE", "LOCALHOST")

    model = RobotModel.from_yaml("dexter")
    t0 = time.perf_counter()
    solver = IKSolver(model)
    build = time.perf_counter() - t0
    home_solver = IKSolver(model, library_size=0)
    print(f"Dexter IK benchmark: {args.count} poses = FK of uniform random joint vectors in the limits "
          f"(seed {args.seed}); Python {platform.python_version()}, numpy {np.__version__}, "
          f"{platform.processor() or platform.machine()}")
    print(f"tolerances: position {solver.position_tolerance * 1e3:g} mm, orientation "
          f"{math.degrees(solver.orientation_tolerance):g} deg, elbow {math.degrees(solver.elbow_tolerance):g} deg; "
          f"solver set-up (seed library of {len(solver.library.q)} entries) {build * 1e3:.0f} ms")
    samples = make_samples(model, args.count, args.seed)
    dropped = sum(s["offset"] < MIN_OFFSET for s in samples)
    print(f"elbow tasks leave out {dropped} of {len(samples)} samples with |v_e| < {MIN_OFFSET * 1e3:.0f} mm "
          f"({100.0 * dropped / len(samples):.2f} %)\n")

    header = f"{'solver':8s} {'task':12s} {'start':11s} {'n':>6s} {'success %':>10s} {'median ms':>10s} " \
             f"{'p99 ms':>9s} {'iter med':>9s} {'restarted %':>12s}"
    print(header)
    print("-" * len(header))
    results = {}
    for task, _, _, _ in TASKS:
        starts = [("cold", solver), ("warm", solver)] + ([] if args.no_home else [("cold, home", home_solver)])
        for start, s in starts:
            rows = run_ours(model, s, samples, task, "warm" if start == "warm" else "cold")
            r = summary(rows)
            results[(task, start)] = r
            print(f"{'ours':8s} {task:12s} {start:11s} {r['n']:6d} {r['success']:10.2f} {r['median']:10.3f} "
                  f"{r['p99']:9.3f} {r['iterations']:9.0f} {r['restarted']:12.2f}", flush=True)
    if not args.no_ikpy:
        try:
            chain = ikpy_chain(model)
        except ImportError:
            print("ikpy not installed (.venv/bin/pip install ikpy): skipped")
        else:
            import ikpy

            tolerances = (solver.position_tolerance, solver.orientation_tolerance, solver.elbow_tolerance)
            count = min(args.ikpy_count, len(samples))
            for start in ("cold", "warm"):
                rows = run_ikpy(model, chain, samples, start, count, tolerances)
                r = summary(rows)
                results[("ikpy", start)] = r
                print(f"{'ikpy':8s} {'pose only':12s} {start:11s} {r['n']:6d} {r['success']:10.2f} "
                      f"{r['median']:10.3f} {r['p99']:9.3f} {'-':>9s} {'-':>12s}", flush=True)
            print(f"\nikpy {ikpy.__version__} on the first {count} poses (cold: from the home pose), "
                  "same tolerances, pose-only task (it has no elbow task).")
            print(f"{'pose only':12s} {'start':6s} {'ours median ms':>15s} {'ikpy median ms':>15s} "
                  f"{'ikpy / ours':>12s} {'ours success %':>15s} {'ikpy success %':>15s}")
            for start in ("cold", "warm"):
                ours, theirs = results[("pose only", start)], results[("ikpy", start)]
                print(f"{'':12s} {start:6s} {ours['median']:15.3f} {theirs['median']:15.3f} "
                      f"{theirs['median'] / ours['median']:12.1f} {ours['success']:15.2f} {theirs['success']:15.2f}")
    fails = {k: v["failures"] for k, v in results.items() if v["failures"] and k[0] != "ikpy"}
    if fails:
        print("\nfailures (ours):", ", ".join(f"{k[0]} / {k[1]}: {v}" for k, v in fails.items()))
    return 0


if __name__ == "__main__":
    sys.exit(main())
