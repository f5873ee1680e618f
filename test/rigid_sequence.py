"""A recorded command sequence for the servo core, and the digest of every measurement it gives.

The ``rigid`` transmission must measure exactly what the servo core measured
before the cable transmission existed. ``test/data/rigid_reference.json`` holds
the SHA-256 of the measurements of :func:`run_sequence` recorded with that code,
one per kind of machine (libm and numpy choose their kernels by CPU, so the
last bits of a simulation differ between machines); :func:`digest_at_commit`
runs that code from the repository's history on a machine not recorded yet.
Run this file to print the digest of the current code (``--commit C``: of the
code at commit C)::

    .venv/bin/python test/rigid_sequence.py [--commit d37c629]
"""

import hashlib
import json
import os
import struct
import subprocess
import sys
import tempfile
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
if __name__ == "__main__" and "--commit" in sys.argv:
    sys.path.insert(0, os.environ["RIGID_SEQUENCE_TREE"])  # the old tree, exported by digest_at_commit
else:
    sys.path.insert(0, str(ROOT))

from dexter_driver.hardware.core import DriverCore  # noqa: E402
from dexter_model import RobotModel  # noqa: E402

REFERENCE = Path(__file__).resolve().parent / "data" / "rigid_reference.json"
PERIOD = 0.004  # controller period, s
OFFSETS = PERIOD * np.arange(10)


def _commands(core, q0, v, periods, digest, motion_id):
    for _ in range(periods):
        t = core.time
        s = np.minimum(t + OFFSETS, 1.0)
        ref = q0 + v * s[:, None] * s[:, None]
        vel = 2.0 * v * s[:, None]
        effort = np.array([core.sim.gravity_torque(q) for q in ref])
        assert core.command(t, OFFSETS, ref.ravel(), vel.ravel(), effort.ravel(), motion_id=motion_id) is None
        for _ in range(4):
            _record(core.step(), digest)


def _record(m, digest):
    position, velocity, effort = m.values
    digest.update(struct.pack(f"<d{3 * len(position)}d", m.time, *position, *velocity, *effort))


def run_sequence(make_core):
    """Tracking, lost commands (brake, trip, hold), a new motion, a stop, a hold of a position; the digest."""
    model = RobotModel.from_yaml("dexter")
    core = make_core(model)
    digest = hashlib.sha256()
    try:
        q0 = core.measurement().position.copy()
        v = 0.3 * model.limits.velocity * np.array([1, -1, 1, 1, -1, 1, -1, 1])
        _commands(core, q0, v, 100, digest, 7)
        for _ in range(600):
            _record(core.step(), digest)
        q1 = core.measurement().position.copy()
        _commands(core, q1, -v, 60, digest, 8)
        core.stop()
        for _ in range(500):
            _record(core.step(), digest)
        assert core.hold(model.home) is None
        for _ in range(800):
            _record(core.step(), digest)
        return digest.hexdigest(), core.steps
    finally:
        core.close()


def rigid_core(model):
    """The rigid servo core, as the sequence was recorded (the code before the cable model had no choice)."""
    return DriverCore(model, brake_after=PERIOD + 0.0005, transmission="rigid")


def old_core(model):
    """The servo core of a commit from before the ``transmission`` parameter (rigid was all there was)."""
    return DriverCore(model, brake_after=PERIOD + 0.0005)


def digest_at_commit(commit, timeout=300):
    """``(digest, steps)`` of :func:`run_sequence` run on this machine by the code of ``commit``, or None when
    the repository's history does not hold it (a shallow clone)."""
    known = subprocess.run(["git", "-C", str(ROOT), "cat-file", "-e", f"{commit}^{{commit}}"], capture_output=True)
    if known.returncode != 0:
        return None
    with tempfile.TemporaryDirectory(prefix="rigid-sequence-") as tree:
        archive = subprocess.run(["git", "-C", str(ROOT), "archive", "--format=tar", commit], capture_output=True,
                                 check=True).stdout
        subprocess.run(["tar", "-x", "-C", tree], input=archive, check=True)
        env = dict(os.environ, RIGID_SEQUENCE_TREE=tree)
        done = subprocess.run([sys.executable, str(Path(__file__).resolve()), "--commit", commit], env=env,
                              capture_output=True, text=True, timeout=timeout, check=True)
    result = json.loads(done.stdout.strip().splitlines()[-1])
    return result["sha256"], result["steps"]


if __name__ == "__main__":
    digest, steps = run_sequence(old_core if "--commit" in sys.argv else rigid_core)
    print(json.dumps({"sha256": digest, "steps": steps}))
