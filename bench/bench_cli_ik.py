"""Benchmark of ``dexter ik --stdin``: a batch of unrelated poses through the command line.

Poses: FK of uniform random joint vectors inside the joint limits (seeded), with
their elbow angle (the move_arm_c task); samples whose elbow offset ``|v_e|``
is below 20 mm are left out (the elbow angle is ill-conditioned there,
DESIGN.md) and counted. The poses are written as JSON lines to one
``dexter ik --stdin`` process, which is run twice:

- default: each line solved on its own (cold, with the seed library);
- ``--chain``: each line warm-started from the previous line's solution (what
  ``--stdin`` did before; meant for the points of a path, not unrelated poses).

Figures: median and p99 of the solver time per pose (``time_ms`` of each
result), the total wall time of the process including Python start-up, the
model and seed library build and the JSON I/O, and the success rate (the
solver's own verdict, checked again with the numpy model).

Usage::

    .venv/bin/python bench/bench_cli_ik.py [--count 1000] [--seed 3]
"""

import argparse
import json
import math
import os
import subprocess
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from _report import table  # noqa: E402
from dexter_model import RobotModel  # noqa: E402
from dexter_model.pose import pose_to_transform, rotation_error  # noqa: E402

MIN_OFFSET_M = 0.020
DEXTER = str(Path(sys.executable).parent / "dexter")


def make_poses(model, count, seed):
    """(JSON lines, joint vectors, left-out count): ``count`` usable poses with elbow angles."""
    rng = np.random.default_rng(seed)
    lines, used, dropped = [], [], 0
    while len(lines) < count:
        q = rng.uniform(model.limits.lower, model.limits.upper)
        angle, _, offset = model.elbow(q)
        if offset < MIN_OFFSET_M:
            dropped += 1
            continue
        lines.append(json.dumps({"p": model.pose(q).tolist(), "elbow": math.degrees(angle)}))
        used.append(q)
    return lines, used, dropped


def check(model, line, result):
    """The result reaches the pose within the solver's tolerances (numpy FK, independent of the solver)."""
    if not result.get("success"):
        return False
    goal = json.loads(line)
    q = model.from_user(result["q"])
    T_goal, T = pose_to_transform(goal["p"]), model.fk(q)
    position_mm = 1000.0 * np.linalg.norm(T_goal[:3, 3] - T[:3, 3])
    orientation_deg = math.degrees(np.linalg.norm(rotation_error(T_goal[:3, :3], T[:3, :3])))
    elbow_deg = abs((goal["elbow"] - math.degrees(model.elbow_angle(q)) + 180.0) % 360.0 - 180.0)
    return position_mm <= 0.0011 and orientation_deg <= 0.0011 and elbow_deg <= 0.0011 and model.within_limits(q)


def run(model, lines, options):
    """(results, total wall s) of one ``dexter ik --stdin`` process."""
    text = "\n".join(lines) + "\n"
    started = time.perf_counter()
    done = subprocess.run([DEXTER, "ik", "--stdin", *options], input=text, capture_output=True, text=True,
                          timeout=3600)
    wall = time.perf_counter() - started
    results = [json.loads(line) for line in done.stdout.splitlines()]
    if len(results) != len(lines):
        raise RuntimeError(f"{len(results)} results for {len(lines)} poses: {done.stderr[-500:]}")
    return results, wall


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--count", type=int, default=1000, help="number of random poses (default 1000)")
    parser.add_argument("--seed", type=int, default=3, help="seed of the random joint vectors (default 3)")
    parser.add_argument("--quick", action="store_true", help="200 poses")
    args = parser.parse_args(argv)
    if args.quick:
        args.count = min(args.count, 200)
    os.environ.setdefault("ROS_AUTOMATIC_DISCOVERY_RANGE", "LOCALHOST")
    model = RobotModel.from_yaml("dexter")
    lines, _, dropped = make_poses(model, args.count, args.seed)
    print(f"dexter ik --stdin: {args.count} unrelated poses (FK of uniform random joint vectors, seed {args.seed}, "
          f"pose + elbow); {dropped} draws with |v_e| < {MIN_OFFSET_M * 1e3:.0f} mm left out")
    rows = []
    for label, options in (("each line on its own (default)", []), ("--chain (warm from the line before)", ["--chain"])):
        results, wall = run(model, lines, options)
        times = np.array([r["time_ms"] for r in results])
        ok = sum(check(model, line, r) for line, r in zip(lines, results))
        rows.append([label, f"{np.median(times):.3f}", f"{np.percentile(times, 99):.2f}", f"{times.sum() / 1e3:.2f}",
                     f"{wall:.2f}", f"{100.0 * ok / len(lines):.1f}"])
    print(table(["mode", "median ms/pose", "p99 ms", "solver total s", "wall s (incl. start-up)", "success %"], rows))
    print(f"start-up and I/O: the wall time minus the solver total ({rows[0][4]} s - {rows[0][3]} s for the default)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
