"""Entry point of the ``dexter`` command: one sub-command per module of this package.

Exit codes (every command): 0 done; 1 understood but not done (the reason is
printed); 2 bad input (the message names the field and the limit); 3 the
suite is not running (the message says how to start it); 130 interrupted.
"""

import argparse
import signal
import sys

from . import fk, move, read, sim, stop
from .command_line import parse, run_command
from .common import EXIT_INTERRUPTED, ros_options


def build_parser():
    """Argument parser with one sub-command per tool."""
    parser = argparse.ArgumentParser(
        prog="dexter", description="Dexter arm tools (Dexter units: mm, degrees). "
        "`dexter up` starts the suite; `dexter COMMAND --help` describes each command.",
        epilog="exit codes: 0 done; 1 not done (reason printed); 2 bad input; 3 suite not running; 130 interrupted")
    parser.add_argument("--config", default="dexter", help="robot configuration name or YAML path (default: dexter)")
    sub = parser.add_subparsers(dest="command", required=True, metavar="COMMAND")
    ros = ros_options()
    from . import up

    up.add_parser(sub, ros)
    read.add_parsers(sub, ros)
    move.add_parsers(sub, ros)
    stop.add_parser(sub, ros)
    sim.add_parsers(sub, ros)
    from . import plot, record, snapshot, watch

    watch.add_parser(sub, ros)
    plot.add_parser(sub, ros)
    snapshot.add_parser(sub, ros)
    record.add_parser(sub, ros)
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
    # Ctrl-C must reach a move even when the shell started this command with SIGINT ignored.
    signal.signal(signal.SIGINT, signal.default_int_handler)
    parser = build_parser()
    args = parse(sys.argv[1:] if argv is None else argv, parser)
    try:
        return run_command(args, parser)
    except KeyboardInterrupt:
        return EXIT_INTERRUPTED


if __name__ == "__main__":
    sys.exit(main())
