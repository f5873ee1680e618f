"""``dexter fk J0 .. J7``: forward kinematics in Dexter units."""

import json
import sys

import numpy as np

from .common import load_model, parse_numbers


def add_parser(sub):
    """Register the ``fk`` sub-command."""
    parser = sub.add_parser(
        "fk",
        help="pose [x y z phi theta psi] (mm, deg) and elbow angle (deg) of joint angles (deg)",
        description="Forward kinematics: joint angles J0..J7 in degrees -> end-effector pose "
        "[x y z] mm, Z-Y-Z Euler [phi theta psi] deg, and the elbow angle in deg.",
    )
    parser.add_argument("q", nargs="*", metavar="J", help="joint angle, degrees (one per joint)")
    parser.add_argument("--json", action="store_true", help='print {"p": [...], "elbow": e}')
    parser.set_defaults(run=run, subparser=parser)


def run(args, parser):
    """Print the pose and elbow angle; returns the exit code."""
    model = load_model(args.subparser, args.config)
    q_user = parse_numbers(args.subparser, args.q, model.n, "fk")
    q = model.from_user(q_user)
    for violation in model.limit_violations(q):
        print(f"warning: {violation}", file=sys.stderr)
    pose = model.pose(q)
    elbow = float(np.degrees(model.elbow_angle(q))) if model.elbow_frames else None
    if args.json:
        print(json.dumps({"p": [float(v) for v in pose], "elbow": elbow}))
    else:
        print(" ".join(f"{v:.6f}" for v in pose))
        if elbow is not None:
            print(f"elbow {elbow:.6f}")
    return 0
