"""Fidelity of the cable-driven Dexter: every figure of the emulation against its model and its target.

Runs the experiments of :mod:`dexter_testing.fidelity` on the driver core (sim
time, no ROS) and prints, each with its target:

- sag: the 2 kg payload on the arm stretched horizontally, the true tip's
  deflection against ``J (C^T K C)^-1 J^T F`` (within 5 %, 1.5-2.5 mm), and
  the encoder pose's distance from the target (<= 0.05 mm);
- repeatability: 20 approaches of home from random joint-space directions,
  the spread (largest distance from the mean) of the true tip (0.2-1.0 mm)
  and of the encoder tip (<= 0.02 mm);
- coupling: turning the J2 motor alone (J3..J7 as ``C^-1`` says), and a
  joint move of J2 alone (true J3..J7 within 0.05 deg);
- ringing after a stop from full speed: the frequency of the true tip about
  the encoder tip against the lowest locked-motor mode of the model (10 %),
  and its decay; ``--figure PATH`` writes the trace as an SVG;
- elasticity compensation: true static pose error at the sag pose (<= 0.2 mm);
- cost: ``DriverCore.step`` CPU per cycle, cable and rigid, and the core's
  real-time factor alone (bench_driver_cycle.py times the node).

Usage::

    .venv/bin/python bench/bench_fidelity.py [--quick] [--figure docs/ringing.svg]
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))

from _report import machine_line  # noqa: E402

from dexter_driver.hardware.core import DriverCore  # noqa: E402
from dexter_testing import fidelity  # noqa: E402


def verdict(ok):
    return "PASS" if ok else "FAIL"


def step_cost(model, transmission, steps):
    """Median thread CPU of one core step (us) and the core's wall-clock real-time factor alone."""
    core = DriverCore(model, transmission=transmission)
    try:
        for _ in range(500):
            core.step()
        cpu = np.empty(steps)
        wall0 = time.perf_counter()
        for i in range(steps):
            c0 = time.thread_time_ns()
            core.step()
            cpu[i] = time.thread_time_ns() - c0
        wall = time.perf_counter() - wall0
        return float(np.median(cpu)) / 1e3, steps * core.period / wall
    finally:
        core.close()


def write_figure(path, ring):
    """An SVG of the true tip's ring about the encoder tip after the stop (no plotting library needed)."""
    t, x = ring["time"], ring["elastic"] * 1e3
    width, height, margin = 640, 240, 40
    scale_x = (width - 2 * margin) / t[-1]
    scale_y = (height - 2 * margin) / 2 / max(float(np.max(np.abs(x))), 1e-9)
    points = " ".join(f"{margin + a * scale_x:.1f},{height / 2 - b * scale_y:.1f}" for a, b in zip(t[::2], x[::2]))
    peak = float(np.max(np.abs(x)))
    svg = f"""<svg xmlns="http://www.w3.org/2000/svg" width="{width}" height="{height}" font-family="sans-serif"
 font-size="12"><rect width="100%" height="100%" fill="white"/>
<line x1="{margin}" y1="{height / 2}" x2="{width - margin}" y2="{height / 2}" stroke="#aaa"/>
<polyline fill="none" stroke="#1f77b4" stroke-width="1.2" points="{points}"/>
<text x="{margin}" y="18">True tip minus encoder tip after a stop of J4 from full speed (mm, +-{peak:.3f})</text>
<text x="{margin}" y="{height - 10}">0 s</text><text x="{width - margin - 20}" y="{height - 10}">{t[-1]:.1f} s</text>
<text x="{width / 2 - 150}" y="{height - 10}">{ring["frequency"]:.2f} Hz measured, {ring["predicted"]:.2f} Hz \
predicted (lowest locked-motor mode)</text>
</svg>
"""
    Path(path).parent.mkdir(parents=True, exist_ok=True)
    Path(path).write_text(svg)


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--quick", action="store_true", help="10 approaches instead of 20, shorter cost run")
    parser.add_argument("--figure", default=None, help="write the ringing trace as an SVG to this path")
    args = parser.parse_args(argv)
    model = fidelity.default_model()
    print("bench_fidelity: the cable-driven Dexter against its model (driver core, sim time)")
    print(machine_line())

    predicted = fidelity.sag_model(model)
    run = fidelity.sag(model)
    simulated = run["payload_sag"]
    off = np.linalg.norm(simulated - predicted) / np.linalg.norm(predicted)
    size = np.linalg.norm(simulated)
    print(f"\nsag, 2 kg payload, arm stretched at q = {fidelity.STRETCHED_DEG} deg:")
    print(f"  model J (C^T K C)^-1 J^T F {np.round(predicted * 1e3, 3)} mm, "
          f"|dx| {np.linalg.norm(predicted) * 1e3:.3f} mm")
    print(f"  simulated (true tip)       {np.round(simulated * 1e3, 3)} mm, |dx| {size * 1e3:.3f} mm: "
          f"{off * 100:.1f} % off the model  {verdict(off <= 0.05)} (<= 5 %); in 1.5-2.5 mm "
          f"{verdict(1.5e-3 <= size <= 2.5e-3)}")
    print(f"  links + payload together: {run['total_sag'] * 1e3:.3f} mm below the encoder pose")
    print(f"  encoder pose to target: {run['encoder_error'] * 1e3:.4f} mm  {verdict(run['encoder_error'] <= 0.05e-3)}"
          " (<= 0.05 mm)")

    approaches = 10 if args.quick else 20
    rep = fidelity.repeatability(model, approaches=approaches)
    print(f"\nrepeatability, home approached {approaches} times from random joint-space directions (+-8 deg):")
    print(f"  true tip spread {rep['true_spread'] * 1e3:.3f} mm  {verdict(0.2e-3 <= rep['true_spread'] <= 1e-3)} "
          f"(0.2-1.0 mm); encoder tip spread {rep['encoder_spread'] * 1e3:.4f} mm  "
          f"{verdict(rep['encoder_spread'] <= 0.02e-3)} (<= 0.02 mm); encoder to target "
          f"{rep['encoder_to_target'] * 1e3:.4f} mm")

    true_change, motor_change, expected, static, band = fidelity.turn_one_motor(model)
    print("\ncoupling:")
    print(f"  J2 motor alone +5 deg (other motors moved <= "
          f"{np.max(np.abs(np.delete(np.degrees(motor_change), 2))):.4f} deg): true links moved "
          f"{np.round(np.degrees(true_change), 3)} deg; C^-1 e2 says {np.round(np.degrees(expected), 3)} deg, less "
          f"the change of the gravity sag {np.round(np.degrees(static), 3)} deg; off that by "
          f"{np.round(np.degrees(np.abs(true_change - static)), 3)} deg, inside the friction band "
          f"{np.round(np.degrees(band), 3)} deg  {verdict(bool(np.all(np.abs(true_change - static) <= band)))}")
    change = np.degrees(fidelity.move_one_joint(model))
    print(f"  joint move of J2 alone +5 deg: true J2 {change[2]:.3f} deg, true J3..J7 moved <= "
          f"{np.max(np.abs(change[3:])):.4f} deg  {verdict(np.max(np.abs(change[3:])) < 0.05)} (< 0.05 deg)")

    ring = fidelity.stop_and_ring(model, joint=4)
    ratio = ring["frequency"] / ring["predicted"] - 1.0
    print("\nringing after a stop of J4 from full speed at home (true tip about the encoder tip):")
    print(f"  {ring['frequency']:.2f} Hz measured, {ring['predicted']:.2f} Hz predicted (lowest mode of the links on "
          f"the cables, motors held: eig(C^T K C, M(q))): {ratio * 100:+.1f} %  {verdict(abs(ratio) <= 0.10)} "
          f"(10 %)")
    damping = ring["decay"] / (2 * np.pi * ring["frequency"])
    print(f"  decay {ring['decay']:.2f} 1/s (damping ratio {damping * 100:.1f} %), peak {ring['amplitude'] * 1e3:.3f} mm;"
          f" modes {np.round(ring['modes'], 1)} Hz")
    if args.figure:
        write_figure(args.figure, ring)
        print(f"  figure written to {args.figure}")

    print("\nelasticity compensation (controller elasticity_compensation:=true, payload known), joint move to the "
          "stretched arm; static error over the last 0.5 s of 3 s held:")
    for payload in (False, True):
        comp_true, comp_encoder = fidelity.compensated_error(model, payload, compensation=True)
        plain_true, _ = fidelity.compensated_error(model, payload, compensation=False)
        print(f"  {'with' if payload else 'without'} payload: true tip to goal {comp_true * 1e3:.3f} mm "
              f"{verdict(comp_true <= 0.2e-3)} (<= 0.2 mm); uncompensated {plain_true * 1e3:.3f} mm; encoder tip "
              f"{comp_encoder * 1e3:.3f} mm beyond the goal (the pre-deflection)")

    steps = 3000 if args.quick else 20000
    print("\ncost of one DriverCore.step (thread CPU, median) and the core's real-time factor alone (sim time per "
          "CPU time of the step, and per wall time: the latter falls with the machine's load):")
    for transmission, target in (("cable", 60.0), ("rigid", 50.0)):
        cpu, rtf = step_cost(model, transmission, steps)
        cpu_rtf = 1e3 / cpu  # 1 ms of sim time per step
        print(f"  {transmission}: {cpu:.1f} us  {verdict(cpu <= target)} (<= {target:.0f} us); RTF {cpu_rtf:.1f}x of "
              f"CPU {verdict(cpu_rtf >= 10.0)} (>= 10x), {rtf:.1f}x of wall time; the node's cycle: "
              "bench/bench_driver_cycle.py")
    return 0


if __name__ == "__main__":
    sys.exit(main())
