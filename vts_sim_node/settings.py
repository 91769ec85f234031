"""Parameters of the simulator node, declared with descriptors and turned into configs."""

from dataclasses import dataclass
from typing import Tuple

from rcl_interfaces.msg import FloatingPointRange
from vts_control.core.parameters import MODEL_SPEC, ModelParameters, ROD_SPEC, RodParameters
from vts_control.nodes.ros_params import build, declare
from vts_sim_node.plant import AXIS_SPEC, BearingAxis, DRIVE_SPEC, DriveLimits, PlantConfig
from vts_sim_node.sensors import ENCODER_SPEC, EncoderConfig

MODES = ('lockstep', 'realtime')
AXES = ('drive', 'bearing')


@dataclass(frozen=True)
class SimSettings:
    """How the node runs: clock mode, rates, lock-step and watchdog settings."""

    mode: str
    control_rate: float
    required_commands: Tuple[str, ...]
    wait_timeout: float
    watchdog_timeout: float
    diagnostics_period: float
    autostart: bool
    initial_link_angle: float
    initial_slider_position: float


def declare_settings(node):
    """Declare every simulator parameter; return (PlantConfig, EncoderConfig, SimSettings)."""
    plant = PlantConfig(
        model=build(ModelParameters, node, 'plant', MODEL_SPEC),
        rod=build(RodParameters, node, 'plant_rod', ROD_SPEC),
        axis=build(BearingAxis, node, 'axis', AXIS_SPEC),
        limits=build(DriveLimits, node, 'limits', DRIVE_SPEC),
        physics_step=declare(node, 'physics_step', 1e-4,
                             'fixed physics step [s]; the control period is sub-stepped'))
    encoders = build(EncoderConfig, node, 'encoders', ENCODER_SPEC)
    mode = declare(node, 'mode', 'lockstep', f'clock mode: one of {", ".join(MODES)}')
    if mode not in MODES:
        raise ValueError(f'parameter mode = {mode!r}: must be one of {", ".join(MODES)}')
    required = tuple(declare(node, 'lockstep.required_commands', list(AXES),
                             'commands the lock-step clock waits for each step'))
    unknown = [name for name in required if name not in AXES]
    if unknown:
        raise ValueError(f'parameter lockstep.required_commands = {list(required)!r}: '
                         f'{unknown[0]!r} is not one of {", ".join(AXES)}')
    settings = SimSettings(
        mode=mode,
        control_rate=_positive(node, 'control_rate', 1000.0,
                               'state publication and command rate [Hz]', 1.0, 10000.0),
        required_commands=required,
        wait_timeout=_positive(node, 'lockstep.wait_timeout', 0.5,
                               'longest wall-clock wait for the commands of one step [s]',
                               1e-4, 60.0, read_only=False),
        watchdog_timeout=_positive(node, 'watchdog.timeout', 0.05,
                                   'command age after which the current is zeroed [s]',
                                   1e-4, 10.0, read_only=False),
        diagnostics_period=_positive(node, 'diagnostics_period', 1.0,
                                     '/diagnostics period [s, sim time]', 0.01, 60.0),
        autostart=declare(node, 'autostart', True,
                          'start stepping once the command and state topics are matched'),
        initial_link_angle=declare(node, 'initial.link_angle', 0.0,
                                   'link (and drive) angle at start [rad]'),
        initial_slider_position=declare(node, 'initial.slider_position', 0.2,
                                        'slider position = active rod length at start [m]'))
    physics_period = 1.0 / settings.control_rate
    if plant.physics_step > physics_period * (1 + 1e-9):
        raise ValueError(f'parameter physics_step = {plant.physics_step:g} s: must not exceed '
                         f'the control period {physics_period:g} s')
    return plant, encoders, settings


def _positive(node, name, default, description, low, high, read_only=True):
    return declare(node, name, default, description, read_only=read_only,
                   floating_point_range=[FloatingPointRange(from_value=low, to_value=high)])
