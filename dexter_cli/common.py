"""Helpers shared by the ``dexter`` sub-commands."""

import math

from dexter_model import RobotModel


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
    try:
        return RobotModel.from_yaml(config)
    except (OSError, KeyError, ValueError) as error:
        parser.error(f"cannot load configuration '{config}': {error}")
