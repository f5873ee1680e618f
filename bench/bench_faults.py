"""The controller lost in the middle of a full-speed move: controlled stop, rebound, hold.

For each transmission (rigid, then the cable-driven default), each driver mode (fast, then realtime)
and each way of losing the controller (SIGKILL; SIGSTOP
then SIGCONT once the arm holds), one fresh suite runs ``dexter_testing.faults.lose_controller``: a
long joint move at velocity 1.0 from home, the controller lost while it cruises, then 10 s of sim
time of hold. Printed per run, from the driver's ``joint_states`` (end-effector by forward
kinematics of the encoder readings):

- the end-effector speed of the reference at the kill (the driver's newest applied command, from
  ``/diagnostics``), mm/s;
- the travel after the kill against what the reference covers (its tracking lag, the braking
  delay, then the synchronised ramp at the joints' acceleration limits) + 1 mm;
- the rebound: how far the arm ever moved back toward the kill point (target <= 0.1 mm);
- the hold drift over the last 10 s of sim time (target <= 0.01 mm);
- the move's answer (must fail, naming the cause), watchdog trips, stale commands dropped.

Run: ``.venv/bin/python bench/bench_faults.py [--quick]`` (``--quick``: fast mode only).
"""

import argparse
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))

from _report import machine_line, table  # noqa: E402

from dexter_testing.environment import BENCH_DOMAINS, isolate  # noqa: E402
from dexter_testing.faults import lose_controller  # noqa: E402


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--quick", action="store_true", help="fast mode only")
    args = parser.parse_args()
    domain = isolate(BENCH_DOMAINS, probe=True)
    print(f"bench_faults: controller lost mid-move | {machine_line()} | ROS_DOMAIN_ID {domain}")
    import rclpy

    rclpy.init()
    runs, errors = [], []
    try:
        for transmission in ("rigid", "cable"):
            for mode in ("fast",) if args.quick else ("fast", "realtime"):
                for how in ("kill", "freeze"):
                    try:
                        figures = lose_controller(how, mode=mode, hold_s=10.0, transmission=transmission)
                    except (TimeoutError, RuntimeError, AssertionError) as error:
                        errors.append(f"{mode}, {transmission}, {how}: {type(error).__name__}: {error}")
                        print(f"  {errors[-1]}", flush=True)
                        continue
                    runs.append(figures)
                    print(f"  {figures.mode}, {how}: travel {figures.travel_mm:.2f} / {figures.allowed_mm:.2f} mm, "
                          f"rebound {figures.rebound_mm:.4f} mm, drift {figures.hold_drift_mm:.5f} mm, "
                          f"{'PASS' if figures.passed else 'FAIL'}", flush=True)
    finally:
        rclpy.try_shutdown()
    rows = [[f.mode, f.how, f"{f.ee_speed_mm_s:.0f}", f"{f.travel_mm:.2f}", f"{f.allowed_mm:.2f}",
             f"{f.lag_mm:.2f}", f"{f.ramp_distance_mm:.2f}", f"{f.rebound_mm:.4f}", f"{f.hold_drift_mm:.5f}",
             f.watchdog_trips, f.stale_commands, f.dropped_commands, "failed" if not f.success else "SUCCEEDED",
             "PASS" if f.passed else "FAIL"] for f in runs]
    print(table(["mode", "lost by", "speed mm/s", "travel mm", "allowed mm", "lag mm", "ramp mm", "rebound mm",
                 "hold drift mm", "trips", "stale sent", "dropped", "move", "verdict"], rows))
    print("\ntargets: travel <= lag + ramp + 1 mm; rebound <= 0.1 mm; hold drift <= 0.01 mm over 10 s of sim time;"
          " the move answers success: false")
    if runs:
        print(f"answer of the last run: {runs[-1].answer}")
    for error in errors:
        print(f"scenario that did not run to its end: {error}")
    return 0 if runs and not errors and all(f.passed for f in runs) else 1


if __name__ == "__main__":
    sys.exit(main())
