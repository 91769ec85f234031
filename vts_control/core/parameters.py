"""
Model parameters (paper Table 1) in SI units, loaded from YAML and validated.

The YAML uses the standard ROS 2 layout (``/**: ros__parameters: model: ...``) so that the
same file feeds both the core and the nodes. Every parameter is declared once in
:data:`MODEL_SPEC` / :data:`ROD_SPEC` with its unit, description and allowed range; nodes
build their ``ParameterDescriptor`` objects from the same table.
"""

from dataclasses import dataclass, fields, replace
import math
import os
from typing import Mapping, NamedTuple

from vts_control.core.errors import ConfigFileError, ParameterError
import yaml

#: rpm/V of the paper's speed constant and its SI value k_b = 60 / (2*pi*173.6) V*s/rad.
SPEED_CONSTANT_RPM_PER_VOLT = 173.6
BACK_EMF_CONSTANT = 60.0 / (2.0 * math.pi * SPEED_CONSTANT_RPM_PER_VOLT)


class ParameterSpec(NamedTuple):
    """Declaration of one numeric parameter: default, unit, range and meaning."""

    default: float
    unit: str
    low: float
    high: float
    description: str


MODEL_SPEC = {
    'link_inertia': ParameterSpec(0.94, 'kg*m^2', 1e-6, 1e3, 'I_l, link inertia (Table 1)'),
    'actuator_inertia': ParameterSpec(
        1.15, 'kg*m^2', 1e-6, 1e3, 'I_a, actuator inertia at the gear output (Table 1)'),
    'link_mass': ParameterSpec(6.81, 'kg', 0.0, 1e3, 'm_l, link mass (Table 1)'),
    'link_length': ParameterSpec(
        0.362, 'm', 0.0, 10.0, 'l_l, distance joint to link centre of mass (Table 1)'),
    'gravity': ParameterSpec(9.81, 'm/s^2', 0.0, 100.0, 'g, gravitational acceleration'),
    'link_coulomb_friction': ParameterSpec(
        3.3e-2, 'N*m', 0.0, 100.0, 'tau_f,l, link Coulomb friction amplitude, eq. (3)'),
    'drive_coulomb_friction': ParameterSpec(
        2.4, 'N*m', 0.0, 100.0, 'tau_coul, drive Coulomb friction, eq. (4)'),
    'drive_viscous_friction': ParameterSpec(
        -0.8, 'N*m*s/rad', -100.0, 100.0,
        "sigma, drive viscous coefficient, eq. (4); negative in the paper's curve fit"),
    'drive_stribeck_friction': ParameterSpec(
        376.1, 'N*m', 0.0, 1e4, 'tau_stri, drive Stribeck amplitude, eq. (4)'),
    'drive_stribeck_form_factor': ParameterSpec(
        -0.13, '1', -10.0, 10.0, 'delta, drive Stribeck form factor, eq. (4)'),
    'drive_stribeck_velocity': ParameterSpec(
        3.6e4, 'rad/s', 1e-9, 1e9, 'V_S, drive Stribeck velocity, eq. (4)'),
    'gear_ratio': ParameterSpec(80.0, '1', 1e-3, 1e5, 'i_G, gear ratio, eq. (8)'),
    'resistance': ParameterSpec(0.4, 'ohm', 0.0, 1e3, 'R, terminal resistance, eq. (9)'),
    'inductance': ParameterSpec(8e-4, 'H', 0.0, 10.0, 'L, terminal inductance, eq. (9)'),
    'torque_constant': ParameterSpec(
        0.055, 'N*m/A', 1e-6, 100.0, 'k_t, motor torque constant, eq. (8)'),
    'back_emf_constant': ParameterSpec(
        BACK_EMF_CONSTANT, 'V*s/rad', 1e-6, 100.0,
        'k_b, speed constant 173.6 rpm/V = 60/(2*pi*173.6) V*s/rad, eq. (9)'),
}

ROD_SPEC = {
    'torsional_rigidity': ParameterSpec(
        15.0, 'N*m^2', 1e-6, 1e6,
        'G*I_t of the torsion rod, eq. (11). ASSUMPTION: the paper gives no value; '
        'a square POM rod with G*I_t = 15 N*m^2 is assumed'),
    'min_bearing_position': ParameterSpec(
        0.04, 'm', 1e-4, 10.0, 'shortest active rod length q_s (stiffest end stop)'),
    'max_bearing_position': ParameterSpec(
        0.40, 'm', 1e-4, 10.0, 'longest active rod length q_s (softest end stop)'),
}


def _check_value(name, value, spec):
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise ParameterError(name, value, f'must be a number in {spec.unit}')
    value = float(value)
    if not math.isfinite(value):
        raise ParameterError(name, value, 'must be finite')
    if not spec.low <= value <= spec.high:
        raise ParameterError(
            name, value, f'allowed range is [{spec.low:g}, {spec.high:g}] {spec.unit}')
    return value


def validate_fields(instance, spec, skip=()):
    """Check every field of a frozen dataclass against its :class:`ParameterSpec`; store floats."""
    for field in fields(instance):
        if field.name not in skip:
            object.__setattr__(instance, field.name, _check_value(
                field.name, getattr(instance, field.name), spec[field.name]))


def read_yaml(path, what):
    """Load a YAML file; a missing/unreadable file or bad YAML becomes a one-line error."""
    path = os.fspath(path)
    try:
        with open(path, encoding='utf-8') as stream:
            return yaml.safe_load(stream)
    except OSError as error:
        raise ConfigFileError(f'{path}: cannot read {what} ({error.strerror})') from None
    except yaml.YAMLError as error:
        raise ConfigFileError(f'{path}: not valid YAML ({error})'.replace('\n', ' ')) from None


@dataclass(frozen=True)
class ModelParameters:
    """Table 1 of the paper in SI units (radians, N*m, kg*m^2)."""

    link_inertia: float = MODEL_SPEC['link_inertia'].default
    actuator_inertia: float = MODEL_SPEC['actuator_inertia'].default
    link_mass: float = MODEL_SPEC['link_mass'].default
    link_length: float = MODEL_SPEC['link_length'].default
    gravity: float = MODEL_SPEC['gravity'].default
    link_coulomb_friction: float = MODEL_SPEC['link_coulomb_friction'].default
    drive_coulomb_friction: float = MODEL_SPEC['drive_coulomb_friction'].default
    drive_viscous_friction: float = MODEL_SPEC['drive_viscous_friction'].default
    drive_stribeck_friction: float = MODEL_SPEC['drive_stribeck_friction'].default
    drive_stribeck_form_factor: float = MODEL_SPEC['drive_stribeck_form_factor'].default
    drive_stribeck_velocity: float = MODEL_SPEC['drive_stribeck_velocity'].default
    gear_ratio: float = MODEL_SPEC['gear_ratio'].default
    resistance: float = MODEL_SPEC['resistance'].default
    inductance: float = MODEL_SPEC['inductance'].default
    torque_constant: float = MODEL_SPEC['torque_constant'].default
    back_emf_constant: float = MODEL_SPEC['back_emf_constant'].default

    def __post_init__(self):
        """Validate every field against :data:`MODEL_SPEC`."""
        validate_fields(self, MODEL_SPEC)

    @property
    def gravity_stiffness(self):
        """m_l*g*l_l in N*m/rad: the linearised gravity term of G_l(q_l), eq. (1)."""
        return self.link_mass * self.gravity * self.link_length

    def without_friction(self):
        """Return a copy with all friction of eqs. (3), (4) set to zero (the ideal system)."""
        return replace(self, link_coulomb_friction=0.0, drive_coulomb_friction=0.0,
                       drive_viscous_friction=0.0, drive_stribeck_friction=0.0)

    def scaled(self, **factors):
        """Return a copy with the named fields multiplied by the given factors."""
        return replace(self, **{name: getattr(self, name) * f for name, f in factors.items()})


@dataclass(frozen=True)
class RodParameters:
    """The torsion rod of eq. (11): K_s = G*I_t / q_s on q_s in [min, max]."""

    torsional_rigidity: float = ROD_SPEC['torsional_rigidity'].default
    min_bearing_position: float = ROD_SPEC['min_bearing_position'].default
    max_bearing_position: float = ROD_SPEC['max_bearing_position'].default

    def __post_init__(self):
        """Validate every field and that the length range is not inverted."""
        validate_fields(self, ROD_SPEC)
        if self.min_bearing_position >= self.max_bearing_position:
            raise ParameterError(
                'min_bearing_position', self.min_bearing_position,
                f'must be below max_bearing_position = {self.max_bearing_position:g} m')


@dataclass(frozen=True)
class VtsConfig:
    """Everything the core needs: the model (Table 1) and the rod map (11)."""

    model: ModelParameters = ModelParameters()
    rod: RodParameters = RodParameters()


def _section(document, path):
    """Return the ``ros__parameters`` mapping of the first node entry holding ``path``."""
    if not isinstance(document, Mapping):
        raise ConfigFileError(f'{path}: expected a mapping of node names, got '
                              f'{type(document).__name__}')
    for node_name, entry in document.items():
        if isinstance(entry, Mapping) and isinstance(entry.get('ros__parameters'), Mapping):
            return entry['ros__parameters']
        raise ConfigFileError(f'{path}: node entry {node_name!r} has no ros__parameters mapping')
    raise ConfigFileError(f'{path}: no node entry with ros__parameters')


def _build(cls, spec, values, where):
    if values is None:
        values = {}
    if not isinstance(values, Mapping):
        raise ConfigFileError(f'{where}: expected a mapping, got {type(values).__name__}')
    unknown = sorted(set(values) - set(spec))
    if unknown:
        raise ParameterError(f'{where}.{unknown[0]}', values[unknown[0]],
                             f'unknown parameter; known: {", ".join(sorted(spec))}')
    try:
        return cls(**values)
    except ParameterError as error:
        raise ParameterError(f'{where}.{error.name}', error.value, error.limit) from None


def plant_rod(path):
    """
    Return the simulated rod of a parameter file: its ``plant_rod.*``, else its ``rod.*``.

    The simulator's true rod (``vts_sim_node``'s ``plant_rod``) defaults to the rod the
    controllers are given; a file that sets only ``rod`` sets both.
    """
    path = os.fspath(path)
    params = _section(read_yaml(path, 'parameter file'), path)
    key = 'plant_rod' if params.get('plant_rod') is not None else 'rod'
    return _build(RodParameters, ROD_SPEC, params.get(key), f'{path}.{key}')


def config_from_mapping(params, where='ros__parameters'):
    """Build a :class:`VtsConfig` from a ``ros__parameters`` mapping (``model:``, ``rod:``)."""
    return VtsConfig(model=_build(ModelParameters, MODEL_SPEC, params.get('model'),
                                  f'{where}.model'),
                     rod=_build(RodParameters, ROD_SPEC, params.get('rod'), f'{where}.rod'))


def load_config(path):
    """Load and validate a parameter YAML file (see ``config/vts_params.yaml``)."""
    path = os.fspath(path)
    document = read_yaml(path, 'parameter file')
    return config_from_mapping(_section(document, path), where=path)


def package_config_path(relative):
    """Return ``config/<relative>`` of the source tree, or of the installed package share."""
    here = os.path.dirname(os.path.abspath(__file__))
    source = os.path.normpath(os.path.join(here, '..', '..', 'config', relative))
    if os.path.exists(source):
        return source
    try:
        from ament_index_python.packages import get_package_share_directory
        return os.path.join(get_package_share_directory('vts_control'), 'config', relative)
    except (ImportError, LookupError):
        return source


def default_config_path():
    """Return the installed ``config/vts_params.yaml`` (or the source tree's copy)."""
    return package_config_path('vts_params.yaml')
