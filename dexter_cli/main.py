"""Entry point of the ``dexter`` command: ``dexter fk ...``, ``dexter ik ...``.

Exit codes: 0 success, 1 the request was understood but cannot be met
(e.g. an unreachable pose), 2 bad input.
"""

import argparse
import sys

from . import fk


def build_parser():
    """Argument parser with one sub-command per tool."""
    parser = argparse.ArgumentParser(prog="dexter", description="Dexter arm tools (Dexter units: mm, degrees).")
    parser.add_argument("--config", default="dexter", help="robot configuration name or YAML path (default: dexter)")
    sub = parser.add_subparsers(dest="command", required=True)
    fk.add_parser(sub)
    try:
        from . import ik
    except ImportError:  # the IK tool ships with the planner
        ik = None
    if ik is not None:
        ik.add_parser(sub)
    return parser


def main(argv=None):
    """Run the ``dexter`` command; returns the process exit code."""
    parser = build_parser()
    args = parser.parse_args(argv)
    return args.run(args, parser)


if __name__ == "__main__":
    sys.exit(main())
