"""``dexter plot -o FILE.png``: joint positions, velocities, efforts and tracking error against sim time.

Live (``--during "move-q ..."`` or ``--seconds S``: records joint_states and
motion_status meanwhile) or from a recording (``dexter plot FILE.mcap -o
FILE.png``). Units: deg, deg/s, N m, deg; time in seconds of simulated time
from the first joint state. matplotlib is imported by this command only.
"""

import sys

import numpy as np

from .common import EXIT_BAD_INPUT, EXIT_FAILED, EXIT_OK, image_size, open_session
from .record import add_window_options, capture_window, check_window

MOTION_STATES = {0: "accepted", 1: "executing", 2: "succeeded", 3: "aborted", 4: "preempted", 5: "stopped",
                 6: "rejected"}
TERMINAL = {2, 3, 4, 5, 6}


def add_parser(sub, ros):
    """Register ``plot``."""
    parser = sub.add_parser("plot", parents=[ros], help="plot joints and tracking error of a move or a recording",
                            description=__doc__.split("\n\n", 1)[1])
    parser.add_argument("input", nargs="?", metavar="FILE.mcap", help="plot this recording instead of a live window")
    parser.add_argument("-o", "--output", required=True, metavar="FILE.png", help="image to write")
    add_window_options(parser)
    parser.add_argument("--size", type=image_size, default=(1200, 900), metavar="WxH",
                        help="image size in pixels (default 1200x900)")
    parser.add_argument("--title", default=None, help="figure title (default: what was plotted)")
    parser.set_defaults(run=run, subparser=parser)


def _stamp(stamp):
    return stamp.sec + 1e-9 * stamp.nanosec


class Series:
    """Joint states and motion statuses as arrays (REP 103 in, Dexter units out)."""

    def __init__(self, states, statuses):
        states = sorted(states, key=lambda m: _stamp(m.header.stamp))
        if not states:
            raise ValueError("no joint_states message to plot")
        self.names = list(states[0].name) or [f"J{i}" for i in range(len(states[0].position))]
        self.t0 = _stamp(states[0].header.stamp)
        self.t = np.array([_stamp(m.header.stamp) for m in states]) - self.t0
        self.position = np.degrees([list(m.position) for m in states])
        self.velocity = np.degrees([list(m.velocity) or [np.nan] * len(self.names) for m in states])
        self.effort = np.array([list(m.effort) or [np.nan] * len(self.names) for m in states])
        statuses = sorted(statuses, key=lambda m: _stamp(m.stamp))
        tracked = [m for m in statuses if len(m.tracking_error) == len(self.names)]
        self.status_t = np.array([_stamp(m.stamp) for m in tracked]) - self.t0
        self.tracking = np.degrees([list(m.tracking_error) for m in tracked]) if tracked else np.zeros((0, len(self.names)))
        self.events = [(_stamp(m.stamp) - self.t0, f"motion {m.motion_id} {MOTION_STATES.get(m.state, m.state)}")
                       for m in statuses if m.state == 0 or m.state in TERMINAL]


def series_from_messages(typed):
    """A :class:`Series` of (type name, message) pairs (other types are ignored)."""
    states = [m for t, m in typed if t == "sensor_msgs/msg/JointState"]
    statuses = [m for t, m in typed if t == "dexter_interfaces/msg/MotionStatus"]
    return Series(states, statuses)


def series_from_mcap(path, ns=None):
    """A :class:`Series` of a recording (the first joint_states topic, or the one of ``ns``)."""
    from .bagfile import decode, read_mcap

    typed, state_topics = [], set()
    for topic, type_name, data, _ in read_mcap(path):
        if type_name in ("sensor_msgs/msg/JointState", "dexter_interfaces/msg/MotionStatus"):
            if type_name == "sensor_msgs/msg/JointState":
                state_topics.add(topic)
            typed.append((topic, type_name, decode(type_name, data)))
    wanted = f"{ns}/joint_states" if ns and f"{ns}/joint_states" in state_topics else min(state_topics, default=None)
    return series_from_messages([(t, m) for topic, t, m in typed
                                 if t != "sensor_msgs/msg/JointState" or topic == wanted])


def render(series, path, size, title):
    """Write the four panels to ``path`` (PNG of exactly ``size`` pixels)."""
    import matplotlib

    matplotlib.use("Agg")
    from matplotlib import pyplot

    dpi = 100
    figure, axes = pyplot.subplots(4, 1, sharex=True, figsize=(size[0] / dpi, size[1] / dpi), dpi=dpi)
    panels = ((series.t, series.position, "position [deg]"), (series.t, series.velocity, "velocity [deg/s]"),
              (series.t, series.effort, "effort [N m]"), (series.status_t, series.tracking, "tracking error [deg]"))
    for ax, (t, values, label) in zip(axes, panels):
        for j, name in enumerate(series.names):
            if len(t):
                ax.plot(t, values[:, j], label=name, linewidth=1.2, marker="." if ax is axes[3] else None)
        ax.set_ylabel(label)
        ax.grid(True, alpha=0.3)
        for when, _ in series.events:
            ax.axvline(when, color="0.5", linestyle=":", linewidth=0.8)
    if not len(series.status_t):
        axes[3].text(0.5, 0.5, "no motion_status with tracking error in this window", ha="center", va="center",
                     transform=axes[3].transAxes)
    axes[0].legend(ncol=len(series.names), loc="upper center", bbox_to_anchor=(0.5, 1.35), fontsize="small")
    axes[-1].set_xlabel("simulated time since the first joint state [s]")
    figure.suptitle(title, y=0.995, fontsize="medium")
    figure.subplots_adjust(left=0.08, right=0.98, top=0.90, bottom=0.07, hspace=0.12)
    figure.savefig(path, dpi=dpi)
    pyplot.close(figure)


def run(args, parser, session=None):
    """Plot a recording or a live window; returns the exit code."""
    if not args.output.endswith(".png"):
        args.subparser.error(f"the output must be a .png file, got '{args.output}'")
    code = EXIT_OK
    if args.input is not None:
        if args.during is not None or args.seconds is not None:
            args.subparser.error("a recording is plotted as it is: no --during or --seconds with FILE.mcap")
        try:
            series = series_from_mcap(args.input, args.ns)
        except FileNotFoundError:
            args.subparser.error(f"no such recording: {args.input}")
        except ValueError as error:
            print(f"dexter: {args.input}: {error}", file=sys.stderr)
            return EXIT_BAD_INPUT
        title = args.title or args.input
    else:
        during = check_window(args, parser)
        series, code = _live(args, session, during)
        if series is None:
            return code or EXIT_FAILED
        title = args.title or (f"dexter {args.during}" if args.during else f"{args.seconds:g} s of {args.ns}")
    render(series, args.output, args.size, title)
    print(f"wrote {args.output} ({args.size[0]}x{args.size[1]} px, {len(series.t)} joint states, "
          f"{len(series.status_t)} motion statuses)")
    return code


def _live(args, session, during):
    from dexter_common.topics import JOINT_STATES, MOTION_STATUS

    from .bagfile import decode

    with open_session(args, session) as s:
        topics = [s.name(JOINT_STATES), s.name(MOTION_STATUS)]
        capture, messages, code = capture_window(s, topics, during, args.seconds, first_topic=topics[0])
    types = [capture.channels[m.topic].type_name for m in messages]
    typed = [(t, decode(t, m.data)) for t, m in zip(types, messages)]
    try:
        return series_from_messages(typed), code
    except ValueError as error:
        print(f"dexter: {error} (is the driver running in {args.ns}?)", file=sys.stderr)
        return None, code
