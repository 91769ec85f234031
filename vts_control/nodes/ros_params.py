"""
Parameter declaration from the core's specification tables, in one place for every node.

Each :class:`~vts_control.core.parameters.ParameterSpec` becomes a ROS parameter with a
description, its unit and a floating-point range, so ROS itself refuses an out-of-range
value at start-up (with the parameter's name) and at run time.
"""

from dataclasses import fields

from rcl_interfaces.msg import FloatingPointRange, ParameterDescriptor, ParameterType
from rclpy.exceptions import InvalidParameterValueException


def describe(spec, read_only=True):
    """Return the ParameterDescriptor of one numeric spec."""
    return ParameterDescriptor(
        description=f'{spec.description} [{spec.unit}]', type=ParameterType.PARAMETER_DOUBLE,
        read_only=read_only,
        floating_point_range=[FloatingPointRange(from_value=float(spec.low),
                                                 to_value=float(spec.high))])


def declare_spec(node, prefix, spec, defaults=None, read_only=True):
    """Declare ``prefix.<name>`` for every entry of ``spec``; return {name: value}."""
    values = {}
    for name, rule in spec.items():
        default = float(getattr(defaults, name)) if defaults is not None else float(rule.default)
        full = f'{prefix}.{name}' if prefix else name
        try:
            parameter = node.declare_parameter(full, default, describe(rule, read_only))
        except InvalidParameterValueException as error:
            raise ValueError(f'parameter {full}: {error} (allowed range [{rule.low:g}, '
                             f'{rule.high:g}] {rule.unit})') from None
        values[name] = parameter.value
    return values


def build(cls, node, prefix, spec, defaults=None, read_only=True):
    """Declare the parameters of a spec table and build the dataclass ``cls`` from them."""
    values = declare_spec(node, prefix, spec, defaults, read_only)
    names = {f.name for f in fields(cls)}
    return cls(**{k: v for k, v in values.items() if k in names})


def declare(node, name, default, description, read_only=True, **descriptor):
    """Declare one non-spec parameter with a description; return its value."""
    return node.declare_parameter(
        name, default, ParameterDescriptor(description=description, read_only=read_only,
                                           **descriptor)).value
