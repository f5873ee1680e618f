"""``dexter record -o FILE.mcap``: a rosbag2 (MCAP storage) of the suite's topics.

Records for ``--seconds`` (wall time) or while a ``--during`` command runs
(e.g. ``--during "move-c 500 -600 100 75 90 90 --elbow 90"``), then writes the
file with the message definitions embedded (``ros2 bag info/play``, Foxglove,
PlotJuggler open it; ``dexter plot FILE.mcap`` plots it). Default topics: the
arm's joint_states, ee_pose, motion_status, motion_request,
planned_trajectory, joint_command, robot_description, and /diagnostics, /tf,
/tf_static; those that do not exist are left out (named on stderr).
``--topics`` replaces the list (relative names are in the arm's namespace).
"""

import sys
import time

from .common import EXIT_FAILED, EXIT_OK, open_session, positive_float

SUITE_NODES = ("dexter_driver", "dexter_planner", "dexter_controller")
#: Wall seconds recorded after a --during command ended (its last status messages).
TAIL_S = 0.5
#: Wall seconds to wait for the suite's nodes to appear in the graph (their publishers are then known).
NODES_TIMEOUT_S = 5.0
#: Wall seconds to wait for the first joint_states before a --during command starts.
FIRST_STATE_TIMEOUT_S = 5.0


def default_topics():
    """The topics recorded when ``--topics`` is not given (relative names are in the arm's namespace)."""
    from dexter_common import topics

    return (topics.JOINT_STATES, topics.EE_POSE, topics.MOTION_STATUS, topics.MOTION_REQUEST,
            topics.PLANNED_TRAJECTORY, topics.JOINT_COMMAND, topics.ROBOT_DESCRIPTION, topics.DIAGNOSTICS,
            topics.TF, topics.TF_STATIC)


def add_window_options(parser):
    """``--during`` and ``--seconds`` (one of them), shared with ``plot``."""
    window = parser.add_mutually_exclusive_group()
    window.add_argument("--during", metavar='"COMMAND ..."',
                        help='record while this command runs, e.g. --during "move-q 20 10 50 10 40 0 30 0"')
    window.add_argument("--seconds", type=positive_float, metavar="S", help="record for S wall seconds")


def add_parser(sub, ros):
    """Register ``record``."""
    parser = sub.add_parser("record", parents=[ros], help="record topics to a rosbag2 MCAP file",
                            description=__doc__.split("\n\n", 1)[1])
    parser.add_argument("-o", "--output", required=True, metavar="FILE.mcap", help="file to write")
    add_window_options(parser)
    parser.add_argument("--topics", nargs="+", metavar="TOPIC",
                        help="topics to record instead of the default list (relative = in the arm's namespace)")
    parser.set_defaults(run=run, subparser=parser)


def check_window(args, parser):
    """Parsed --during command (or None); a usage error when neither window option is given.

    Parameters
    ----------
    args : argparse.Namespace
        The recording command's parsed arguments.
    parser : argparse.ArgumentParser
        The ``dexter`` parser, which parses the ``--during`` command.
    """
    from .during import parse_during

    if args.during is None and args.seconds is None:
        args.subparser.error("give --seconds S or --during \"COMMAND ...\"")
    return parse_during(args.during, parser, args.subparser) if args.during is not None else None


def wait_for_nodes(session, names, timeout):
    """Wait until the suite's nodes are in the graph (its publishers are then known); True if all are."""
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        if all(session.name(n) in session.node_names() for n in names):
            return True
        time.sleep(0.05)
    return False


def capture_window(session, topics, during, seconds, first_topic=None):
    """Record ``topics`` while ``during`` runs (or for ``seconds``); returns (capture, messages, exit code)."""
    from .capture import Capture
    from .during import run_during

    from dexter_common.topics import READ_ARM_Q
    from dexter_interfaces.srv import ReadArmQ

    session.client(ReadArmQ, READ_ARM_Q)  # the driver is there (else SuiteNotRunning, exit code 3)
    wait_for_nodes(session, SUITE_NODES, NODES_TIMEOUT_S)
    capture = Capture(session, topics)
    capture.start()
    code = EXIT_OK
    try:
        capture.wait_matched(FIRST_STATE_TIMEOUT_S)
        if first_topic is not None and not capture.wait_for(first_topic, FIRST_STATE_TIMEOUT_S):
            print(f"dexter: no message on {first_topic} within {FIRST_STATE_TIMEOUT_S:g} s", file=sys.stderr)
        if during is not None:
            code = run_during(during, session)
            time.sleep(TAIL_S)
        else:
            time.sleep(seconds)
    except KeyboardInterrupt:
        print("dexter: interrupted; writing what was recorded", file=sys.stderr)
    messages = capture.stop()
    for topic, lost in capture.losses().items():
        print(f"dexter: {lost} message(s) of {topic} were lost before they reached this process "
              "(the publisher's history is short and the machine was busy)", file=sys.stderr)
    return capture, messages, code


def run(args, parser, session=None):
    """Record and write the file; returns the exit code (the --during command's when it failed)."""
    from dexter_common.topics import JOINT_STATES

    from .bagfile import write_mcap

    during = check_window(args, parser)
    if not args.output.endswith(".mcap"):
        args.subparser.error(f"the output must be a .mcap file, got '{args.output}'")
    with open_session(args, session) as s:
        topics = [s.name(t) for t in (args.topics or default_topics())]
        first = s.name(JOINT_STATES) if s.name(JOINT_STATES) in topics else None
        capture, messages, code = capture_window(s, topics, during, args.seconds, first_topic=first)
    counts = write_mcap(args.output, capture.channels, messages)
    total = sum(counts.values())
    print(f"wrote {args.output}: {total} messages on {len(counts)} topics")
    for topic in sorted(counts):
        print(f"  {topic:40s} {counts[topic]:7d}  {capture.channels[topic].type_name}")
    missing = [t for t in topics if t not in counts]
    for topic in missing:
        reason = capture.skipped.get(topic, "no publisher")
        print(f"dexter: not recorded: {topic} ({reason})", file=sys.stderr)
    return code if counts else (code or EXIT_FAILED)
