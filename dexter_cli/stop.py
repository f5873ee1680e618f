"""``dexter stop``: halt any motion (controlled stop, then hold), the ``stop`` service."""

import json

from .common import EXIT_FAILED, EXIT_OK, json_option, open_session


def add_parser(sub, ros):
    """Register ``stop``."""
    parser = sub.add_parser("stop", parents=[ros, json_option()], help="stop any motion; the arm holds",
                            description="Call the stop service: a running motion ends with a controlled stop "
                            "(each joint decelerates at its limit), then the arm holds its position.")
    parser.set_defaults(run=run, subparser=parser)


def run(args, parser, session=None):
    """Stop the arm; returns the exit code."""
    from std_srvs.srv import Trigger

    from dexter_common.topics import STOP

    with open_session(args, session) as s:
        # Stopping twice is harmless: the call may be repeated if its answer is lost.
        response = s.call(Trigger, STOP, timeout=10.0, repeatable=True)
    if args.json:
        print(json.dumps({"success": bool(response.success), "message": response.message}))
    else:
        print(response.message)
    return EXIT_OK if response.success else EXIT_FAILED
