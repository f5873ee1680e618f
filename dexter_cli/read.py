"""``dexter q`` and ``dexter c``: read the arm (read_arm_q, read_arm_c) in Dexter units."""

import json
import sys

from .common import EXIT_FAILED, EXIT_OK, format_numbers, json_option, numbers_json, open_session


def add_parsers(sub, ros):
    """Register ``q`` and ``c``."""
    parents = [ros, json_option()]
    q = sub.add_parser("q", parents=parents, help="measured joint angles J0..J7 (deg), read_arm_q",
                       description="Read the measured joint angles J0..J7 in degrees (read_arm_q). "
                       'Text: one line of 8 numbers. JSON: {"q": [...], "message": "..."}.')
    q.set_defaults(run=run_q, subparser=q)
    c = sub.add_parser("c", parents=parents, help="measured pose (mm, deg) and elbow angle (deg), read_arm_c",
                       description="Read the measured end-effector pose [x y z] mm, Z-Y-Z [phi theta psi] deg "
                       "and the elbow angle in deg (read_arm_c). Text: the pose on one line, then 'elbow E'. "
                       'JSON: {"p": [...], "elbow": e, "message": "..."}.')
    c.set_defaults(run=run_c, subparser=c)


def read_q(session):
    """``read_arm_q`` response (repeatable call)."""
    from dexter_common.topics import READ_ARM_Q
    from dexter_interfaces.srv import ReadArmQ

    return session.call(ReadArmQ, READ_ARM_Q, repeatable=True, timeout=10.0)


def read_c(session):
    """``read_arm_c`` response (repeatable call)."""
    from dexter_common.topics import READ_ARM_C
    from dexter_interfaces.srv import ReadArmC

    return session.call(ReadArmC, READ_ARM_C, repeatable=True, timeout=10.0)


def _failed(response):
    print(f"dexter: the driver could not read the arm: {response.message}", file=sys.stderr)
    return EXIT_FAILED


def run_q(args, parser, session=None):
    """Print the joint angles; returns the exit code."""
    with open_session(args, session) as s:
        response = read_q(s)
    if not response.success:
        return _failed(response)
    if args.json:
        print(json.dumps({"q": numbers_json(response.q), "message": response.message}))
    else:
        print(format_numbers(response.q, 4))
    return EXIT_OK


def run_c(args, parser, session=None):
    """Print the pose and the elbow angle; returns the exit code."""
    with open_session(args, session) as s:
        response = read_c(s)
    if not response.success:
        return _failed(response)
    if args.json:
        print(json.dumps({"p": numbers_json(response.p), "elbow": numbers_json([response.elbow])[0],
                          "message": response.message}))
    else:
        print(format_numbers(response.p, 3))
        print(f"elbow {response.elbow:.3f}")
    return EXIT_OK
