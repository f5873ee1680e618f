"""``--during "COMMAND ..."`` of ``record`` and ``plot``: a command run in-process while recording.

The command shares the recording command's session (one node, one
discovery), so nothing is missed between its start and the recording's.
"""

import shlex

#: Commands that may run during a recording.
ALLOWED = ("move-q", "move-c", "move-c7", "stop", "q", "c")


def parse_during(parser, text):
    """Parsed arguments of a ``--during`` command line, or a usage error (exit code 2)."""
    from .main import parse

    try:
        argv = shlex.split(text)
    except ValueError as error:
        parser.error(f"--during: {error}")
    if not argv or argv[0] not in ALLOWED:
        parser.error(f"--during takes one of {', '.join(ALLOWED)} with its arguments, got '{text}'")
    args = parse(argv)
    if argv[0].startswith("move-"):
        from .move import build_goal

        build_goal(args)  # its numbers are checked before anything is recorded
    return args


def run_during(args, session):
    """Run parsed ``--during`` arguments in ``session``; returns its exit code."""
    from .main import run_command

    args.ns = session.ns
    return run_command(args, None, session=session)
