"""PID step-response table per joint, with and without the 2 kg payload (DriverCore, no ROS).

For each joint J0..J7: a ``DriverCore`` at the home pose (1 kHz, gravity
compensation off: the integrator holds the arm, as in the driver's default)
runs 100 holding steps, then ``core.hold(target)`` with the joint's target 5
degrees above its measured position (a bare step: no reference velocity,
no feed-forward), and steps on for ``--seconds`` (1.5 s) of sim time. The
trace is the encoder reading the servo closes on (the cable arm's default transmission: the motor
encoders decoupled), as in ``test/test_driver_units.py::step_response``.

Figures of the normalised response ``y = (q - q0) / 5 deg``:

- rise time: first time y >= 0.9 minus first time y >= 0.1;
- overshoot: ``100 (max y - 1)`` %, 0 if it never exceeds 1;
- settling time: end of the last step with ``|y - 1| > 2 %``;
- steady-state error: ``|y - 1| * 5 deg`` at the end (1.5 s);
- peak torque: largest ``|tau|`` the PID applied to the stepped joint, and
  the largest change from its holding torque, against the joint's effort limit;
- largest excursion of the other joints (deg) during the step (coupling).

PASS when settling <= 0.5 s and overshoot <= 5 % (the spec).

Usage::

    .venv/bin/python bench/bench_pid_steps.py [--quick] [--seconds 1.5] [--rate 1000]
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from dexter_driver.hardware.core import DriverCore  # noqa: E402
from dexter_model import RobotModel  # noqa: E402
from _report import table  # noqa: E402

STEP_DEG = 5.0
SETTLE_SPEC_S = 0.5
OVERSHOOT_SPEC_PCT = 5.0
BAND = 0.02


def step_response(model, joint, payload, seconds, rate):
    core = DriverCore(model, control_rate_hz=rate, payload=payload)
    try:
        for _ in range(100):
            core.step()
        q_start = core.measurement().position.copy()
        holding = core.measurement().effort[joint]
        target = core.measurement().position.copy()
        target[joint] += np.radians(STEP_DEG)
        reason = core.hold(target)
        if reason:
            raise RuntimeError(f"J{joint}: hold refused: {reason}")
        count = int(round(seconds * core.rate))
        q = np.empty((count, model.n))
        tau = np.empty(count)
        for k in range(count):
            m = core.step()
            tau[k] = m.effort[joint]
            q[k] = core.measurement().position
        return q, q_start, tau, holding, core.period
    finally:
        core.close()


def figures(model, joint, payload, seconds, rate):
    q, q0, tau, holding, dt = step_response(model, joint, payload, seconds, rate)
    y = (q[:, joint] - q0[joint]) / np.radians(STEP_DEG)
    t = (np.arange(y.size) + 1) * dt  # sample k is the state after k + 1 periods of the step
    i10 = np.nonzero(y >= 0.1)[0]
    i90 = np.nonzero(y >= 0.9)[0]
    rise = (t[i90[0]] - t[i10[0]]) if i10.size and i90.size else float("nan")
    overshoot = max(0.0, 100.0 * (y.max() - 1.0))
    outside = np.nonzero(np.abs(y - 1.0) > BAND)[0]
    settle = t[outside[-1]] if outside.size else 0.0
    settled = outside.size == 0 or outside[-1] < y.size - 1
    ss_error = abs(y[-1] - 1.0) * STEP_DEG
    others = np.delete(np.arange(model.n), joint)
    coupling = float(np.degrees(np.abs(q[:, others] - q0[others]).max()))
    limit = float(model.limits.effort[joint])
    ok = settled and settle <= SETTLE_SPEC_S and overshoot <= OVERSHOOT_SPEC_PCT
    return {
        "rise": rise, "overshoot": overshoot, "settle": settle if settled else float("inf"), "ss": ss_error,
        "peak": float(np.abs(tau).max()), "dpeak": float(np.abs(tau - holding).max()), "limit": limit,
        "saturated": bool(np.any(np.abs(tau) >= limit - 1e-9)), "coupling": coupling, "ok": ok,
    }


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--quick", action="store_true", help="shorter run (1.0 s per step)")
    parser.add_argument("--seconds", type=float, default=None, help="sim seconds after the step (1.5)")
    parser.add_argument("--rate", type=float, default=1000.0, help="control rate, Hz (1000)")
    args = parser.parse_args()
    seconds = args.seconds or (1.0 if args.quick else 1.5)
    model = RobotModel.from_yaml("dexter")
    home = model.to_user(model.home)
    print(f"bench_pid_steps: {STEP_DEG:g} deg step per joint at home {np.round(home, 1).tolist()} deg, "
          f"{args.rate:.0f} Hz, {seconds:g} s of sim time after the step; spec: 2 % settling <= {SETTLE_SPEC_S} s, "
          f"overshoot <= {OVERSHOOT_SPEC_PCT:g} %")
    started = time.perf_counter()
    results = {}
    for payload in (False, True):
        for joint in range(model.n):
            results[payload, joint] = figures(model, joint, payload, seconds, args.rate)
    wall = time.perf_counter() - started

    headers = ["joint", "rise 10-90 % s", "overshoot %", "settle 2 % s", f"ss error deg @{seconds:g}s",
               "peak |tau| Nm", "peak |tau - hold| Nm", "limit Nm", "others moved deg", "verdict"]
    failures = []
    for payload in (False, True):
        print(f"\n{'with the 2 kg payload (payload gains)' if payload else 'without payload'}")
        rows = []
        for joint in range(model.n):
            r = results[payload, joint]
            settle = f"{r['settle']:.3f}" if np.isfinite(r["settle"]) else "not settled"
            rows.append([f"J{joint}", f"{r['rise']:.3f}", f"{r['overshoot']:.2f}", settle, f"{r['ss']:.5f}",
                         f"{r['peak']:.2f}" + (" (sat)" if r["saturated"] else ""), f"{r['dpeak']:.2f}",
                         f"{r['limit']:.0f}", f"{r['coupling']:.3f}", "PASS" if r["ok"] else "FAIL"])
            if not r["ok"]:
                failures.append(f"J{joint}{' payload' if payload else ''}")
        print(table(headers, rows))
        settles = [results[payload, j]["settle"] for j in range(model.n)]
        overs = [results[payload, j]["overshoot"] for j in range(model.n)]
        print(f"median over joints: settle {np.median(settles):.3f} s (worst {max(settles):.3f}), "
              f"overshoot {np.median(overs):.2f} % (worst {max(overs):.2f})")
    print(f"\n{16 - len(failures)}/16 steps meet the spec" + (f"; FAIL: {', '.join(failures)}" if failures else "")
          + f"  ({wall:.1f} s wall)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
