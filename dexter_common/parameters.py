"""Declaring a node's settings as ROS parameters, each with its type, default, description and range.

The settings themselves (fields, defaults from the robot configuration,
limits) are declared once, as a dataclass of :mod:`dexter_model.settings`;
this module turns them into ROS parameters and back.
"""

from rcl_interfaces.msg import FloatingPointRange, IntegerRange, ParameterDescriptor

from dexter_model.settings import check, default_value, specs

#: Every node's first parameter: which robot configuration its other defaults come from.
CONFIG_PARAMETER = "config"
CONFIG_DESCRIPTION = "robot configuration: a name in the installed config directory (dexter, scara) or a YAML path"


def _descriptor(kind, spec):
    descriptor = ParameterDescriptor(description=spec.description, read_only=spec.read_only,
                                     dynamic_typing=spec.dynamic_typing)
    if spec.low is not None and kind is float:
        descriptor.floating_point_range = [FloatingPointRange(from_value=float(spec.low), to_value=float(spec.high))]
    elif spec.low is not None and kind is int:
        descriptor.integer_range = [IntegerRange(from_value=int(spec.low), to_value=int(spec.high), step=1)]
    if spec.choices:
        descriptor.additional_constraints = "one of: " + ", ".join(spec.choices)
    return descriptor


def declare_all(node, settings_class, config):
    """Declare every field of ``settings_class`` on ``node``; return the settings the parameters give.

    Parameters
    ----------
    node : rclpy.node.Node
        The node that owns the parameters.
    settings_class : type
        A frozen settings dataclass of :mod:`dexter_model.settings` (``SettingsBase``).
    config : dict
        Robot configuration holding the defaults.

    Returns
    -------
    object
        An instance of ``settings_class``.

    Raises
    ------
    ValueError
        A value outside its range or choices; the message names the parameter and the limit.
    """
    values = {}
    for name, kind, spec in specs(settings_class):
        value = node.declare_parameter(name, default_value(kind, spec, config), _descriptor(kind, spec)).value
        values[name] = check(name, kind, spec, value)
    return settings_class(**values)


def declare_config(node):
    """Declare the ``config`` parameter and return its value."""
    descriptor = ParameterDescriptor(description=CONFIG_DESCRIPTION, read_only=True)
    return node.declare_parameter(CONFIG_PARAMETER, "dexter", descriptor).value
