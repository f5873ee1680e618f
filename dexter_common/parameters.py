"""Declaring a node's parameters once, each with its type, default, description and range."""

from dataclasses import dataclass

from rcl_interfaces.msg import FloatingPointRange, IntegerRange, ParameterDescriptor


@dataclass(frozen=True)
class Param:
    """One parameter: name, default (its type is the parameter's type), description with units.

    ``choices`` restricts a string; ``low``/``high`` bound a number.
    """

    name: str
    default: object
    description: str
    read_only: bool = True
    low: float = None
    high: float = None
    choices: tuple = ()


def declare_all(node, params):
    """Declare every parameter of ``params`` on ``node`` and return their validated values.

    Returns
    -------
    dict
        name -> value.

    Raises
    ------
    ValueError
        A value outside its range or choices; the message names the limit.
    """
    values = {}
    for p in params:
        descriptor = ParameterDescriptor(description=p.description, read_only=p.read_only)
        if p.low is not None and isinstance(p.default, float):
            descriptor.floating_point_range = [FloatingPointRange(from_value=float(p.low), to_value=float(p.high))]
        elif p.low is not None and isinstance(p.default, int) and not isinstance(p.default, bool):
            descriptor.integer_range = [IntegerRange(from_value=int(p.low), to_value=int(p.high), step=1)]
        if p.choices:
            descriptor.additional_constraints = "one of: " + ", ".join(p.choices)
        value = node.declare_parameter(p.name, p.default, descriptor).value
        if p.choices and value not in p.choices:
            raise ValueError(f"parameter {p.name} = '{value}' must be one of {', '.join(p.choices)}")
        if p.low is not None and not p.low <= value <= p.high:
            raise ValueError(f"parameter {p.name} = {value} outside [{p.low}, {p.high}]")
        values[p.name] = value
    return values


#: Every node's first parameter: which robot configuration its other defaults come from.
CONFIG_PARAM = Param("config", "dexter",
                     "robot configuration: a name in the installed config directory (dexter, scara) or a YAML path")


def declare_config(node):
    """Declare the ``config`` parameter and return its value."""
    return declare_all(node, [CONFIG_PARAM])["config"]
