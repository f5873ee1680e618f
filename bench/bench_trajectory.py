"""Benchmark of the joint trajectory generators on Dexter's reference move.

Reference move: home -> [90, 30, -40, 60, 10, 45, -30, 20] deg. Home and the
joint limits come from ``config/dexter.yaml`` when it exists (``home_deg`` or
``home``; ``limits.max_velocity`` / ``limits.max_acceleration`` in deg/s and
deg/s^2), else from the placeholders of DESIGN.md.

Prints:

- the synchronised trapezoid's duration against ruckig's (same velocity and
  acceleration limits, infinite jerk = acceleration-limited profile, minimum
  duration with time synchronisation) and their ratio (target <= 1.01);
- the quintic duration (seed 000 minimum time);
- per joint, peak |velocity| / vmax and peak |acceleration| / amax of each
  profile, from dense sampling (must be <= 1);
- the median cost of one ``sample(t)`` call.

Run: ``.venv/bin/python bench/bench_trajectory.py`` (ruckig from
requirements-bench.txt).
"""

import math
import sys
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from dexter_planner.cartesian import CartesianLine  # noqa: E402
from dexter_planner.trajectory import Quintic, Trapezoidal  # noqa: E402

TARGET_DEG = [90.0, 30.0, -40.0, 60.0, 10.0, 45.0, -30.0, 20.0]
PLACEHOLDER_HOME_DEG = [0.0, 30.0, 0.0, 60.0, 0.0, 45.0, 0.0, 0.0]
PLACEHOLDER_VMAX_DEG = [25.0, 25.0, 35.0, 35.0, 45.0, 45.0, 60.0, 60.0]


def load_setup():
    """Home [deg], vmax [deg/s], amax [deg/s^2] and where they came from."""
    home, vmax = PLACEHOLDER_HOME_DEG, PLACEHOLDER_VMAX_DEG
    amax = [2.0 * v for v in vmax]
    source = "DESIGN.md placeholders"
    path = ROOT / "config" / "dexter.yaml"
    if path.is_file():
        import yaml

        cfg = yaml.safe_load(path.read_text(encoding="utf-8")) or {}
        limits = cfg.get("limits", {}) or {}
        home = cfg.get("home_deg", cfg.get("home", home))
        vmax = limits.get("max_velocity", vmax)
        amax = limits.get("max_acceleration", [2.0 * v for v in vmax])
        source = str(path.relative_to(ROOT))
    return (np.array(home, float), np.array(vmax, float), np.array(amax, float),
            source)


def ruckig_duration(q0, q1, vmax, amax):
    """Minimum synchronised duration from ruckig, acceleration-limited."""
    try:
        from ruckig import InputParameter, Result, Ruckig, Trajectory
    except ImportError:
        return None, "ruckig not installed (pip install -r requirements-bench.txt)"
    n = len(q0)
    inp = InputParameter(n)
    inp.current_position = list(q0)
    inp.target_position = list(q1)
    inp.max_velocity = list(vmax)
    inp.max_acceleration = list(amax)
    # infinite jerk makes ruckig plan second-order (trapezoidal) profiles;
    # default synchronisation is Time: all joints finish together
    inp.max_jerk = [math.inf] * n
    traj = Trajectory(n)
    result = Ruckig(n).calculate(inp, traj)
    if result != Result.Working:
        return None, f"ruckig failed: {result}"
    import ruckig

    return traj.duration, f"ruckig {getattr(ruckig, '__version__', '?')}, max_jerk = inf"


def peaks(traj, vmax, amax, m=200001):
    ts = np.linspace(0.0, traj.duration, m)
    _, qd, qdd = traj.sample_many(ts)
    return np.max(np.abs(qd), axis=0) / vmax, np.max(np.abs(qdd), axis=0) / amax


def median_call_us(fn, duration, calls=20000):
    ts = np.random.default_rng(0).uniform(0.0, duration, calls)
    out = np.empty(calls)
    for i, t in enumerate(ts):
        start = time.perf_counter_ns()
        fn(t)
        out[i] = time.perf_counter_ns() - start
    return float(np.median(out)) / 1e3


def mixed_ratios(cases=200):
    """Phase vs time sync against ruckig when vmax/amax differ per joint."""
    rng = np.random.default_rng(1)
    phase, timed = [], []
    for _ in range(cases):
        q0, q1 = np.zeros(8), rng.uniform(-2.0, 2.0, 8)
        vmax, amax = rng.uniform(0.3, 1.5, 8), rng.uniform(0.3, 6.0, 8)
        t_ref, _ = ruckig_duration(q0, q1, vmax, amax)
        phase.append(Trapezoidal(q0, q1, vmax, amax).duration / t_ref)
        timed.append(Trapezoidal(q0, q1, vmax, amax, sync="time").duration / t_ref)
    print(f"{cases} random moves, per-joint vmax/amax ratios differ "
          "(duration / ruckig: min  median  max)")
    for name, r in (("phase sync", phase), ("time sync", timed)):
        r = np.array(r)
        print(f"  {name:10s}  {r.min():.4f}  {np.median(r):.4f}  {r.max():.4f}")
    print()


def main():
    home_deg, vmax_deg, amax_deg, source = load_setup()
    q0, q1 = np.deg2rad(home_deg), np.deg2rad(TARGET_DEG)
    vmax, amax = np.deg2rad(vmax_deg), np.deg2rad(amax_deg)

    trap = Trapezoidal(q0, q1, vmax, amax)
    trap_time = Trapezoidal(q0, q1, vmax, amax, sync="time")
    quin = Quintic(q0, q1, vmax, amax)
    t_ruckig, ruckig_note = ruckig_duration(q0, q1, vmax, amax)

    print(f"reference move (home and limits from {source})")
    print(f"  home   [deg] {np.array2string(home_deg, precision=1)}")
    print(f"  target [deg] {np.array2string(np.array(TARGET_DEG), precision=1)}")
    print()
    print("durations")
    print(f"  trapezoidal, phase sync     {trap.duration:9.6f} s   "
          f"(ta = {trap.ta[0]:.6f} s, default)")
    print(f"  trapezoidal, time sync      {trap_time.duration:9.6f} s")
    if t_ruckig is None:
        print(f"  ruckig                      {ruckig_note}")
    else:
        ratio = trap.duration / t_ruckig
        verdict = "OK" if ratio <= 1.01 else "ABOVE TARGET"
        print(f"  ruckig                      {t_ruckig:9.6f} s   ({ruckig_note})")
        print(f"  trapezoidal / ruckig        {ratio:9.6f}     target <= 1.01: {verdict}")
    print(f"  quintic (seed 000 minimum)  {quin.duration:9.6f} s   "
          f"(x{quin.duration / trap.duration:.3f} the trapezoid)")
    print()

    tv, ta = peaks(trap, vmax, amax)
    sv, sa = peaks(trap_time, vmax, amax)
    qv, qa = peaks(quin, vmax, amax)
    print("per-joint peaks from 200001 samples (must be <= 1)")
    print("  joint  move[deg]  vmax[deg/s]  amax[deg/s2] | trap v/vmax  a/amax |"
          " quintic v/vmax  a/amax")
    for j in range(len(q0)):
        print(f"  J{j}   {TARGET_DEG[j] - home_deg[j]:9.1f}  {vmax_deg[j]:11.1f}"
              f"  {amax_deg[j]:12.1f} | {tv[j]:11.4f}  {ta[j]:6.4f} |"
              f" {qv[j]:14.4f}  {qa[j]:6.4f}")
    worst = max(tv.max(), ta.max(), qv.max(), qa.max(), sv.max(), sa.max())
    print(f"  (time-sync trapezoid: worst v/vmax {sv.max():.4f}, a/amax {sa.max():.4f})")
    print(f"  worst ratio {worst:.12f}  -> {'OK' if worst <= 1 + 1e-9 else 'LIMIT EXCEEDED'}")
    print()

    if t_ruckig is not None:
        mixed_ratios()
    line = CartesianLine([0.5, -0.5, 0.0], np.eye(3), [0.3, -0.2, 0.2],
                         np.array([[0.0, -1.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, 1.0]]),
                         0.2, math.radians(45.0))
    ts_batch = np.linspace(0.0, trap.duration, 1000)
    batch_us = median_call_us(lambda _t: trap.sample_many(ts_batch), trap.duration, 2000)
    print("cost of one call (median)")
    print(f"  Trapezoidal.sample(t)        {median_call_us(trap.sample, trap.duration):7.2f} us")
    print(f"  Quintic.sample(t)            {median_call_us(quin.sample, quin.duration):7.2f} us")
    print(f"  CartesianLine.sample(t)      {median_call_us(line.sample, line.duration):7.2f} us")
    print(f"  Trapezoidal.sample_many(1000 times) {batch_us:7.1f} us")


if __name__ == "__main__":
    main()
