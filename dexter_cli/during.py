"""``--during "COMMAND ..."`` of ``record`` and ``plot``: a command run in-process while recording.

The command shares the recording command's session (one node, one
discovery), so nothing is missed between its start and the recording's.
The ``dexter`` parser is passed in (the recording command's ``run`` gets it),
so this module needs nothing of ``main``.
"""

import shlex

from .command_line import parse, run_command

#: Commands that may run during a recording.
ALLOWED = ("move-q", "move-c", "move-c7", "stop", "q", "c")


def parse_during(text, parser, subparser):
    """Parsed arguments of a ``--during`` command line, or a usage error (exit code 2).

    Parameters
    ----------
    text : str
        The ``--during`` value, e.g. ``"move-q 20 10 50 10 40 0 30 0"``.
    parser : argparse.ArgumentParser
        The ``dexter`` parser, which parses the command.
    subparser : argparse.ArgumentParser
        The recording command's parser, which reports a usage error.
    """
    try:
        argv = shlex.split(text)
    except ValueError as error:
        subparser.error(f"--during: {error}")
    if not argv or argv[0] not in ALLOWED:
        subparser.error(f"--during takes one of {', '.join(ALLOWED)} with its arguments, got '{text}'")
    args = parse(argv, parser)
    if argv[0].startswith("move-"):
        from .move import build_goal

        build_goal(args)  # its numbers are checked before anything is recorded
    return args


def run_during(args, session):
    """Run parsed ``--during`` arguments in ``session``; returns its exit code."""
    args.ns = session.ns
    return run_command(args, None, session=session)
