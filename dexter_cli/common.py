"""Helpers shared by the ``dexter`` sub-commands: exit codes, parent parsers, number parsing."""

import argparse
import contextlib
import math
import os



def parse_numbers(parser, values, count, what):
    """Parse ``count`` finite floats or stop with a usage error (exit code 2)."""
    if len(values) != count:
        parser.error(f"{what} needs exactly {count} numbers, got {len(values)}")
    numbers = []
    for text in values:
        try:
            number = float(text)
        except ValueError:
            parser.error(f"{what}: '{text}' is not a number")
        if not math.isfinite(number):
            parser.error(f"{what}: '{text}' is not a finite number")
        numbers.append(number)
    return numbers


def load_model(parser, config):
    """Robot model of a configuration, or a usage error naming the problem."""
    from dexter_model import RobotModel

    try:
        return RobotModel.from_yaml(config)
    except (OSError, KeyError, ValueError) as error:
        parser.error(f"cannot load configuration '{config}': {error}")


#: Exit codes of every ``dexter`` command.
EXIT_OK = 0            # done
EXIT_FAILED = 1        # understood but not done (unreachable pose, motion aborted, busy, ...)
EXIT_BAD_INPUT = 2     # bad input: the message names the field and the limit
EXIT_NO_SUITE = 3      # the suite (or a node of it) is not running: the message says how to start it
EXIT_INTERRUPTED = 130  # Ctrl-C

DEFAULT_NAMESPACE = "/dexter"


def ros_options():
    """Parent parser of the commands that talk to a running suite: ``--ns``."""
    parent = argparse.ArgumentParser(add_help=False)
    parent.add_argument("--ns", default=os.environ.get("DEXTER_NS", DEFAULT_NAMESPACE), metavar="NS",
                        help="namespace of the arm (default: $DEXTER_NS or /dexter)")
    return parent


def json_option():
    """Parent parser of the reading commands: ``--json``."""
    parent = argparse.ArgumentParser(add_help=False)
    parent.add_argument("--json", action="store_true", help="print JSON instead of text")
    return parent


@contextlib.contextmanager
def open_session(args, session=None):
    """The session a command runs in: ``session`` when given (``--during``), else a new one closed after."""
    if session is not None:
        yield session
        return
    from .session import Session

    own = Session(args.ns)
    try:
        yield own
    finally:
        own.close()


def finite_or_none(value):
    """A float for JSON: None when it is not finite (JSON has no NaN)."""
    value = float(value)
    return value if math.isfinite(value) else None


def numbers_json(values):
    """A list of floats for JSON (non-finite values as null)."""
    return [finite_or_none(v) for v in values]


def format_numbers(values, digits):
    """One line of numbers with ``digits`` decimals, separated by spaces."""
    return " ".join(f"{float(v):.{digits}f}" for v in values)


def velocity_ratio(text):
    """argparse type of ``--velocity``: a ratio of the maximum velocity in (0, 1]."""
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"'{text}' is not a number") from None
    if not math.isfinite(value) or not 0.0 < value <= 1.0:
        raise argparse.ArgumentTypeError(f"{text} outside (0, 1]: it is a ratio of the maximum velocity")
    return value


def positive_float(text):
    """argparse type: a finite number > 0."""
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"'{text}' is not a number") from None
    if not math.isfinite(value) or value <= 0.0:
        raise argparse.ArgumentTypeError(f"{text} must be a finite number > 0")
    return value


def image_size(text):
    """argparse type of ``--size WIDTHxHEIGHT`` (pixels, 16..8192 each)."""
    try:
        width, height = (int(v) for v in text.lower().split("x"))
    except ValueError:
        raise argparse.ArgumentTypeError(f"'{text}' is not WIDTHxHEIGHT in pixels (e.g. 800x600)") from None
    for name, value in (("width", width), ("height", height)):
        if not 16 <= value <= 8192:
            raise argparse.ArgumentTypeError(f"{name} {value} px outside [16, 8192]")
    return width, height


def finite_float(text):
    """argparse type: a finite float."""
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"'{text}' is not a number") from None
    if not math.isfinite(value):
        raise argparse.ArgumentTypeError(f"'{text}' is not a finite number")
    return value
