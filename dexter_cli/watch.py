"""``dexter watch``: a live table of the joints, the pose and the elbow (``--json``: one line per sample).

Samples come from the read services (read_arm_q, read_arm_c: the encoder
reading in Dexter units) at ``--rate`` Hz of wall time; the motion column from
``motion_status``. On a terminal the table is redrawn in place; piped, each
sample is printed as a block (or as one JSON line with ``--json``). Ends after
``--count`` samples or ``--seconds``, or on Ctrl-C (exit code 0).
"""

import json
import sys
import time

from .common import EXIT_OK, json_option, numbers_json, open_session, positive_float
from .read import read_c, read_q

STATE_NAMES = {0: "accepted", 1: "executing", 2: "succeeded", 3: "aborted", 4: "preempted", 5: "stopped",
               6: "rejected"}
POSE_LABELS = ("x mm", "y mm", "z mm", "phi deg", "theta deg", "psi deg")


def add_parser(sub, ros):
    """Register ``watch``."""
    parser = sub.add_parser("watch", parents=[ros, json_option()], help="live table of joints, pose and elbow",
                            description="Watch the arm: joint angles (deg), pose (mm, deg) and elbow angle (deg) "
                            "from the read services, and the motion state from motion_status. --json streams "
                            "one JSON object per sample.")
    parser.add_argument("--rate", type=positive_float, default=5.0, metavar="HZ",
                        help="samples per wall second (default 5)")
    parser.add_argument("--count", type=int, default=0, metavar="N", help="stop after N samples (default: never)")
    parser.add_argument("--seconds", type=positive_float, default=None, metavar="S",
                        help="stop after S wall seconds (default: never)")
    parser.set_defaults(run=run, subparser=parser)


class MotionWatch:
    """The latest motion_status of the arm's namespace."""

    def __init__(self, session):
        from rclpy.qos import QoSProfile, ReliabilityPolicy

        from dexter_common.topics import MOTION_STATUS
        from dexter_interfaces.msg import MotionStatus

        self.latest = None
        session.node.create_subscription(MotionStatus, session.name(MOTION_STATUS), self._on_status,
                                         QoSProfile(depth=10, reliability=ReliabilityPolicy.RELIABLE))

    def _on_status(self, msg):
        self.latest = msg

    def summary(self):
        """JSON-ready dict of the latest status, or None when no motion was seen."""
        m = self.latest
        if m is None:
            return None
        return {"motion_id": int(m.motion_id), "state": STATE_NAMES.get(m.state, str(m.state)),
                "progress": float(m.progress), "time_remaining_s": float(m.time_remaining), "message": m.message}


def sample(session, motion):
    """One sample: wall time, q (deg), p (mm, deg), elbow (deg), motion summary."""
    q, c = read_q(session), read_c(session)
    return {"wall_time": time.time(), "ok": bool(q.success and c.success), "q": numbers_json(q.q),
            "p": numbers_json(c.p), "elbow": numbers_json([c.elbow])[0], "motion": motion.summary(),
            "message": q.message}


def table(ns, s):
    """Lines of the text table of one sample."""
    motion = s["motion"]
    if motion is None:
        state = "no motion seen"
    else:
        state = f"motion {motion['motion_id']} {motion['state']} {100.0 * motion['progress']:.0f}%"
        if motion["state"] == "executing":
            state += f", {motion['time_remaining_s']:.2f} s left (sim)"
    lines = [f"Dexter {ns}  {time.strftime('%H:%M:%S', time.localtime(s['wall_time']))}  {state}"]
    if not s["ok"]:
        return lines + [f"  reading unavailable: {s['message']}"]
    names = [f"J{i}" for i in range(len(s["q"]))]
    lines.append("  joint " + " ".join(f"{n:>9}" for n in names))
    lines.append("  deg   " + " ".join(f"{v:9.3f}" for v in s["q"]))
    lines.append("  pose  " + "  ".join(f"{label.split()[0]} {v:.2f}" for label, v in zip(POSE_LABELS, s["p"]))
                 + "  (mm, deg)")
    lines.append(f"  elbow {s['elbow']:.3f} deg")
    return lines


def run(args, parser, session=None):
    """Watch until the count, the time or Ctrl-C; returns the exit code."""
    tty = sys.stdout.isatty()
    period = 1.0 / args.rate
    with open_session(args, session) as s:
        motion = MotionWatch(s)
        started = time.monotonic()
        shown = 0
        count = 0
        try:
            while True:
                tick = time.monotonic()
                item = sample(s, motion)
                count += 1
                if args.json:
                    print(json.dumps(item), flush=True)
                else:
                    lines = table(s.ns, item)
                    if tty and shown:
                        sys.stdout.write(f"\x1b[{shown}F\x1b[J")
                    print("\n".join(lines) if tty else "\n".join(lines) + "\n", flush=True)
                    shown = len(lines)
                if args.count and count >= args.count:
                    break
                if args.seconds is not None and time.monotonic() - started >= args.seconds:
                    break
                time.sleep(max(period - (time.monotonic() - tick), 0.0))
        except KeyboardInterrupt:
            pass
    return EXIT_OK
