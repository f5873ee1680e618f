"""Regenerate the README's pictures with the dexter command: plots of real moves, a snapshot of the arm.

    .venv/bin/python scripts/make_docs.py [--out docs]      (what `make docs` runs)

Starts a fast-mode suite with `dexter up` in a ROS domain of its own (so that a
suite you run meanwhile is not disturbed), plots a joint move and then a
Cartesian move while they run, takes a snapshot of the arm where it stopped,
and stops the suite.
"""

import argparse
import os
import random
import signal
import subprocess
import sys
import time
from pathlib import Path

BIN = Path(sys.executable).parent
JOINT_MOVE = "move-q 30 15 40 10 50 -20 35 10 --velocity 0.8"
CARTESIAN_MOVE = "move-c 640 -520 300 50 70 90 --elbow 100 --velocity 0.8"


def dexter(*args):
    print("$ dexter " + " ".join(f'"{a}"' if " " in a else a for a in args), flush=True)
    subprocess.run([str(BIN / "dexter"), *args], check=True)


def wait_ready(up, timeout):
    deadline = time.monotonic() + timeout
    for line in up.stdout:
        print(line, end="")
        if "suite ready" in line:
            return
        if time.monotonic() > deadline:
            raise TimeoutError(f"dexter up did not get ready in {timeout} s")
    raise RuntimeError(f"dexter up exited with {up.wait()}")


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", default="docs", help="directory of the pictures (default docs)")
    args = parser.parse_args()
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    os.environ.setdefault("ROS_AUTOMATIC_DISCOVERY_RANGE", "LOCALHOST")
    os.environ["ROS_DOMAIN_ID"] = str(random.SystemRandom().randint(120, 220))
    up = subprocess.Popen([str(BIN / "dexter"), "up", "--fast"], stdout=subprocess.PIPE, text=True,
                          start_new_session=True)
    try:
        wait_ready(up, 120)
        dexter("plot", "-o", str(out / "move_q.png"), "--size", "1000x760", "--during", JOINT_MOVE,
               "--title", f'dexter plot --during "{JOINT_MOVE}"')
        dexter("plot", "-o", str(out / "move_c.png"), "--size", "1000x760", "--during", CARTESIAN_MOVE,
               "--title", f'dexter plot --during "{CARTESIAN_MOVE}"')
        dexter("snapshot", "-o", str(out / "arm.png"), "--size", "800x600")
    finally:
        up.send_signal(signal.SIGINT)
        try:
            up.wait(60)
        except subprocess.TimeoutExpired:
            os.killpg(up.pid, signal.SIGKILL)
    print("wrote " + ", ".join(str(out / n) for n in ("arm.png", "move_q.png", "move_c.png")))
    return 0


if __name__ == "__main__":
    sys.exit(main())
