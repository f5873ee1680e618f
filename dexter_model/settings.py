"""Node settings declared once: typed frozen dataclasses whose defaults come from the robot configuration.

Each field of a settings class carries its :class:`Spec` (description with
units, range or choices, and where its default lives: a key of the robot
configuration, or a fixed value for what the configuration does not
describe, such as the driver's ``mode``). The same class serves both ways in:

- without ROS (tests, benchmarks, the closed loop): ``Settings.from_config(config)``;
- in a node: :func:`dexter_common.parameters.declare_all` declares every field
  as a ROS parameter with that default and returns the instance built from the
  parameter values (the configuration, overridden by ``--ros-args -p``).

Field names are the ROS parameter names; units are in the names or the descriptions.
"""

import dataclasses
import math
from dataclasses import dataclass

_MISSING = object()


@dataclass(frozen=True)
class Spec:
    """How one setting is declared and checked.

    Attributes
    ----------
    description : str
        What it does, with its unit.
    config_key : str
        Dotted path of its default in the robot configuration (e.g. ``"planner.sample_rate_hz"``), or "".
    default : object
        Default when ``config_key`` is empty.
    low, high : float
        Inclusive range of a number (None: unbounded).
    choices : tuple of str
        Allowed values of a string (empty: any).
    read_only : bool
        Fixed once the node runs (every setting today: the nodes read them at start-up).
    dynamic_typing : bool
        Any parameter type is accepted (e.g. a string or a list of numbers); its user checks the value.
    """

    description: str
    config_key: str = ""
    default: object = None
    low: float = None
    high: float = None
    choices: tuple = ()
    read_only: bool = True
    dynamic_typing: bool = False


def setting(description, *, config_key="", default=_MISSING, low=None, high=None, choices=(), dynamic_typing=False):
    """A dataclass field described by a :class:`Spec`; give ``config_key`` or ``default``."""
    if (config_key == "") == (default is _MISSING):
        raise ValueError(f"setting '{description}': give exactly one of config_key or default")
    spec = Spec(description, config_key, None if default is _MISSING else default, low, high, tuple(choices),
                dynamic_typing=bool(dynamic_typing))
    return dataclasses.field(metadata={"spec": spec})


def specs(cls):
    """``(name, type, Spec)`` of every field of a settings class, in declaration order."""
    hints = {f.name: f.type for f in dataclasses.fields(cls)}
    return [(f.name, _python_type(hints[f.name]), f.metadata["spec"]) for f in dataclasses.fields(cls)]


def _python_type(annotation):
    types = {"float": float, "int": int, "bool": bool, "str": str}
    return types.get(annotation, annotation) if isinstance(annotation, str) else annotation


def _lookup(config, key):
    node = config
    for part in key.split("."):
        if not isinstance(node, dict) or part not in node:
            raise KeyError(f"configuration lacks '{key}'")
        node = node[part]
    return node


def default_value(kind, spec, config):
    """Default of one setting: the configuration's value (converted to ``kind``) or the fixed default."""
    value = _lookup(config, spec.config_key) if spec.config_key else spec.default
    if kind is float and isinstance(value, (int, float)) and not isinstance(value, bool):
        return float(value)
    if kind is int and isinstance(value, float) and value.is_integer():
        return int(value)
    return value


def check(name, kind, spec, value):
    """Raise ValueError naming the setting and its limit when ``value`` is not acceptable; returns ``value``."""
    if spec.dynamic_typing:
        return value
    if kind is float and isinstance(value, int) and not isinstance(value, bool):
        value = float(value)
    if not isinstance(value, kind) or (kind is int and isinstance(value, bool)):
        raise ValueError(f"parameter {name} = {value!r} must be of type {kind.__name__}")
    if kind is float and not math.isfinite(value):
        raise ValueError(f"parameter {name} = {value} must be a finite number")
    if spec.choices and value not in spec.choices:
        raise ValueError(f"parameter {name} = '{value}' must be one of {', '.join(spec.choices)}")
    if spec.low is not None and value < spec.low or spec.high is not None and value > spec.high:
        raise ValueError(f"parameter {name} = {value} outside [{spec.low}, {spec.high}]")
    return value


class SettingsBase:
    """Mixin of every settings dataclass: construction from a configuration, with overrides."""

    @classmethod
    def from_config(cls, config, **overrides):
        """Settings with the defaults of ``config`` (a robot configuration dict) and ``overrides``.

        Raises
        ------
        ValueError
            An override names no setting, or a value is outside its range or choices.
        """
        fields = specs(cls)
        unknown = set(overrides) - {name for name, _, _ in fields}
        if unknown:
            raise ValueError(f"unknown setting(s) of {cls.__name__}: {', '.join(sorted(unknown))}")
        values = {}
        for name, kind, spec in fields:
            value = overrides[name] if name in overrides else default_value(kind, spec, config)
            values[name] = check(name, kind, spec, value)
        return cls(**values)
