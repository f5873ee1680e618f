"""Parsing a ``dexter`` command line and running it: what ``main`` does, and ``--during`` does in-process.

It builds no parser itself: the caller passes the top-level parser in, so the sub-command modules that run
other commands (``record`` and ``plot`` with ``--during``) need not import ``main``, which imports them.
"""

import sys

from .common import EXIT_FAILED, EXIT_NO_SUITE

ROS_ARGS = "--ros-args"


def split_ros_args(argv):
    """(dexter arguments, ROS arguments after ``--ros-args``, or None)."""
    if ROS_ARGS not in argv:
        return list(argv), None
    i = argv.index(ROS_ARGS)
    return list(argv[:i]), list(argv[i + 1:])


def parse(argv, parser):
    """Parsed arguments of a command line (``--ros-args ...`` only for ``up``).

    Parameters
    ----------
    argv : list of str
        The command line without the program name.
    parser : argparse.ArgumentParser
        The ``dexter`` parser (``main.build_parser``).
    """
    own, ros_args = split_ros_args(argv)
    args = parser.parse_args(own)
    if ros_args is not None and args.command != "up":
        args.subparser.error("--ros-args is for `dexter up` only (it is passed to every node)")
    args.ros_args = ros_args or []
    return args


def run_command(args, parser, session=None):
    """Run parsed arguments; errors of a running suite become exit codes.

    Parameters
    ----------
    args : argparse.Namespace
        Parsed arguments; ``args.run`` is the sub-command's function.
    parser : argparse.ArgumentParser or None
        The ``dexter`` parser, handed on to the sub-command.
    session : dexter_cli.session.Session, optional
        A session to run in (``--during``); the command opens its own without it.
    """
    from .session import CallFailed, SuiteNotRunning

    try:
        return args.run(args, parser, session=session) if session is not None else args.run(args, parser)
    except SuiteNotRunning as error:
        print(f"dexter: {error}", file=sys.stderr)
        return EXIT_NO_SUITE
    except CallFailed as error:
        print(f"dexter: {error}", file=sys.stderr)
        return EXIT_FAILED
