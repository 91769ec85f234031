"""
Gains of the link controller: one frozen dataclass, declared once in :data:`GAIN_SPEC`.

Two control laws share the table (``mode``):

- ``observer`` (default): a steady-state Kalman filter on the linearised elastic joint (1),
  augmented with a link and a drive torque disturbance, driven by the commands as the plant
  sees them (delayed, held); state feedback placed on the sampled loop, the state predicted
  to when the command acts; adaptive feed-forward of the given tones; the spring torque held
  by the drive's static friction while the drive stands still;
- ``classic``: the first controller (cascade on filtered velocity errors), kept for
  comparison, with its own former gains in :data:`CLASSIC_GAINS`.

The bandwidths mean the link and drive loop in both laws: the placed closed-loop pole pairs
(observer) or the cascade loops (classic). Time steps come from the measurement stamps;
``sample_period`` is only the nominal period the loop is designed and checked for.
"""

from dataclasses import dataclass, fields, replace

from vts_control.core.errors import ParameterError
from vts_control.core.parameters import ParameterSpec, validate_fields

MODES = ('observer', 'classic')

GAIN_SPEC = {
    'link_bandwidth': ParameterSpec(1.5, 'Hz', 0.01, 50.0, 'link loop bandwidth'),
    'link_damping': ParameterSpec(0.9, '1', 0.05, 5.0, 'link loop damping ratio'),
    'drive_bandwidth': ParameterSpec(6.0, 'Hz', 0.1, 200.0, 'drive loop bandwidth'),
    'drive_damping': ParameterSpec(0.9, '1', 0.05, 5.0, 'drive loop damping ratio'),
    'link_friction_smoothing': ParameterSpec(
        0.3, 'rad/s', 1e-4, 10.0, 'width of the link friction sign (3) in eq. (5)'),
    'drive_friction_smoothing': ParameterSpec(
        0.01, 'rad/s', 1e-4, 10.0, 'width of the drive friction sign (4) feed-forward, '
        'evaluated on the desired drive velocity'),
    'torque_limit': ParameterSpec(80.0, 'N*m', 0.1, 1e4, 'drive torque saturation'),
    'velocity_filter': ParameterSpec(
        15.0, 'Hz', 0.1, 1e4, 'classic: low-pass on the velocity errors of the feedback'),
    'sample_period': ParameterSpec(
        1e-3, 's', 1e-5, 0.1, 'nominal period the loop is designed and checked for (the '
        'time steps themselves come from the stamps)'),
    'gap_limit': ParameterSpec(
        0.01, 's', 1e-4, 1.0, 'a longer gap between states re-initialises the observer'),
    'bridge_limit': ParameterSpec(
        0.04, 's', 1e-4, 1.0, 'after a longer gap than gap_limit but up to this one the '
        'observer keeps its disturbances and the tones their corrections'),
    'delay_margin': ParameterSpec(
        1.0, 'periods', 0.0, 5.0, 'extra command latency the loop must stay stable with'),
    'observer_torque_noise': ParameterSpec(
        0.02, 'N*m*s^0.5', 1e-6, 1e3, 'Kalman: white torque noise on the drive (the link '
        'gets 1/10 of it)'),
    'observer_disturbance_rate': ParameterSpec(
        5.0, 'N*m/s^0.5', 1e-6, 1e4, 'Kalman: random-walk rate of the drive torque '
        'disturbance (friction); the link disturbance gets 1/100 of it'),
    'link_resolution': ParameterSpec(
        9.587e-5, 'rad', 1e-9, 0.1, 'link encoder step (2^16 counts/rev): measurement noise'),
    'drive_resolution': ParameterSpec(
        3.927e-5, 'rad', 1e-9, 0.1, 'drive encoder step (160,000 counts/rev)'),
    'harmonic_rate': ParameterSpec(
        1.0, '1/s', 0.0, 20.0, 'adaptation rate of the tone feed-forward (0: off)'),
    'harmonic_limit': ParameterSpec(
        5.0, 'N*m', 0.0, 100.0, 'bound on the amplitude of each adapted tone'),
    'harmonic_freeze': ParameterSpec(
        1.0, 's', 0.0, 60.0, 'adaptation frozen this long after a tone frequency changes'),
    'friction_hold': ParameterSpec(
        0.7, '1', 0.0, 0.95, 'share of the drive static friction used to hold the spring '
        'torque while the drive stands still (0: off)'),
    'hold_speed': ParameterSpec(
        0.02, 'rad/s', 1e-5, 10.0, 'drive speed (desired + estimated) below which it '
        'counts as standing still'),
    'fault_link_damping': ParameterSpec(
        0.3, '1', 0.01, 2.0, 'damped hold: damping ratio injected into the link swing'),
    'fault_drive_bandwidth': ParameterSpec(
        5.0, 'Hz', 0.1, 50.0, 'damped hold: bandwidth of the drive position hold'),
    'fault_torque_limit': ParameterSpec(
        40.0, 'N*m', 0.1, 1e4, 'damped hold: torque saturation'),
}


@dataclass(frozen=True)
class LinkControlGains:
    """Gains of the link controller (see :data:`GAIN_SPEC`; ``mode`` in :data:`MODES`)."""

    mode: str = 'observer'
    link_bandwidth: float = GAIN_SPEC['link_bandwidth'].default
    link_damping: float = GAIN_SPEC['link_damping'].default
    drive_bandwidth: float = GAIN_SPEC['drive_bandwidth'].default
    drive_damping: float = GAIN_SPEC['drive_damping'].default
    link_friction_smoothing: float = GAIN_SPEC['link_friction_smoothing'].default
    drive_friction_smoothing: float = GAIN_SPEC['drive_friction_smoothing'].default
    torque_limit: float = GAIN_SPEC['torque_limit'].default
    velocity_filter: float = GAIN_SPEC['velocity_filter'].default
    sample_period: float = GAIN_SPEC['sample_period'].default
    gap_limit: float = GAIN_SPEC['gap_limit'].default
    bridge_limit: float = GAIN_SPEC['bridge_limit'].default
    delay_margin: float = GAIN_SPEC['delay_margin'].default
    observer_torque_noise: float = GAIN_SPEC['observer_torque_noise'].default
    observer_disturbance_rate: float = GAIN_SPEC['observer_disturbance_rate'].default
    link_resolution: float = GAIN_SPEC['link_resolution'].default
    drive_resolution: float = GAIN_SPEC['drive_resolution'].default
    harmonic_rate: float = GAIN_SPEC['harmonic_rate'].default
    harmonic_limit: float = GAIN_SPEC['harmonic_limit'].default
    harmonic_freeze: float = GAIN_SPEC['harmonic_freeze'].default
    friction_hold: float = GAIN_SPEC['friction_hold'].default
    hold_speed: float = GAIN_SPEC['hold_speed'].default
    fault_link_damping: float = GAIN_SPEC['fault_link_damping'].default
    fault_drive_bandwidth: float = GAIN_SPEC['fault_drive_bandwidth'].default
    fault_torque_limit: float = GAIN_SPEC['fault_torque_limit'].default

    def __post_init__(self):
        """Validate the numbers against :data:`GAIN_SPEC` and ``mode`` against :data:`MODES`."""
        if self.mode not in MODES:
            raise ParameterError('mode', self.mode, f'must be one of {", ".join(MODES)}')
        validate_fields(self, GAIN_SPEC, skip=('mode',))

    def changed(self, other):
        """Return ``name = value`` for each field that differs from ``other`` (for messages)."""
        return [f'{f.name} = {getattr(self, f.name)!r}' for f in fields(self)
                if getattr(self, f.name) != getattr(other, f.name)]


#: The first controller's law and gains (outer link loop 3 Hz, drive loop 10 Hz, 0.05 rad/s).
CLASSIC_GAINS = replace(LinkControlGains(), mode='classic', link_bandwidth=3.0,
                        drive_bandwidth=10.0, drive_friction_smoothing=0.05, friction_hold=0.0,
                        harmonic_rate=0.0)


def gains_in_file(path, base):
    """
    Return ``base`` with the link controller's ``gains.*`` of a ROS parameter file.

    Read from the node entries that reach the link controller (``/**`` and any name ending
    in ``link_controller``), nested (``gains: {drive_bandwidth: 12.0}``) or dotted
    (``gains.drive_bandwidth: 12.0``), later entries over earlier ones. An unknown name or a
    value out of range raises :class:`ParameterError` naming it.
    """
    from vts_control.core.parameters import read_yaml
    document = read_yaml(path, 'parameter file')
    values = {}
    for name, entry in (document.items() if isinstance(document, dict) else ()):
        params = entry.get('ros__parameters') if isinstance(entry, dict) else None
        if not isinstance(params, dict) or not (
                name == '/**' or str(name).rstrip('/').endswith('link_controller')):
            continue
        nested = params.get('gains')
        values.update(nested if isinstance(nested, dict) else {})
        values.update({k[len('gains.'):]: v for k, v in params.items()
                       if str(k).startswith('gains.')})
    known = {f.name for f in fields(LinkControlGains)}
    unknown = sorted(set(values) - known)
    if unknown:
        raise ParameterError(f'gains.{unknown[0]}', values[unknown[0]],
                             f'unknown gain in {path}; known: {", ".join(sorted(known))}')
    return replace(base, **values)
