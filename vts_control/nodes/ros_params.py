"""
Parameter declaration from the core's specification tables, in one place for every node.

Each :class:`~vts_control.core.parameters.ParameterSpec` becomes a ROS parameter with a
description, its unit and a floating-point range, so ROS itself refuses an out-of-range
value at start-up (with the parameter's name) and at run time.
"""

from dataclasses import fields, replace

from rcl_interfaces.msg import (
    FloatingPointRange, ParameterDescriptor, ParameterType, SetParametersResult)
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


class LiveParameters:
    """
    Parameters a user tunes while the node runs, as control_toolbox's PidROS does it.

    Each group is a spec-backed dataclass (declared with ``read_only=False``): a change is
    validated in the on-set callback by building the new dataclass (its ``__post_init__``
    names the value and the range) and by the group's own ``check`` (e.g. the stability of a
    sampled loop), refused with that text if it fails, and applied in the post-set callback.
    Every other parameter of the node stays read-only and says so in its descriptor.
    """

    def __init__(self, node):
        """Register the on-set and post-set callbacks on ``node`` (under its guard)."""
        self.node, self.groups, self.pending = node, {}, {}
        node.add_on_set_parameters_callback(node.guard.parameters(self._on_set))
        node.add_post_set_parameters_callback(node.guard.wrap(self._post_set, 'post-set'))

    def group(self, prefix, cls, spec, apply, check=None, defaults=None, extra=None):
        """
        Declare ``prefix.*`` live; return the initial dataclass (already checked).

        ``extra``: {field: (default, description)} of fields outside the numeric spec
        (a mode string, say), declared live under the same prefix.
        """
        values = declare_spec(self.node, prefix, spec, defaults, read_only=False)
        for name, (default, description) in (extra or {}).items():
            values[name] = declare(self.node, f'{prefix}.{name}', default, description,
                                   read_only=False)
        names = {f.name for f in fields(cls)}
        current = cls(**{k: v for k, v in values.items() if k in names})
        if check is not None:
            check(current)
        self.groups[prefix] = [cls, current, apply, check]
        return current

    def value(self, name, default, description, apply, check=None, **descriptor):
        """Declare one live scalar parameter; return its value."""
        value = declare(self.node, name, default, description, read_only=False, **descriptor)
        if check is not None:
            check(value)
        self.groups[name] = [None, value, apply, check]
        return value

    def _on_set(self, parameters):
        self.pending = {}
        for key, (cls, current, _, check) in self.groups.items():
            if cls is None:
                changed = [p.value for p in parameters if p.name == key]
                candidate = changed[-1] if changed else None
            else:
                updates = {p.name[len(key) + 1:]: p.value for p in parameters
                           if p.name.startswith(key + '.')}
                candidate = replace(current, **updates) if updates else None
            if candidate is None:
                continue
            if check is not None:
                check(candidate)          # raises ValueError naming the value and the limit
            self.pending[key] = candidate
        return SetParametersResult(successful=True)

    def _post_set(self, _parameters):
        pending, self.pending = self.pending, {}
        for key, candidate in pending.items():
            self.groups[key][1] = candidate
            self.groups[key][2](candidate)
