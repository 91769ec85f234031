"""Parameters of the simulator node, declared with descriptors and turned into configs."""

from dataclasses import dataclass
import math
from typing import Tuple

from rcl_interfaces.msg import FloatingPointRange, IntegerRange
from vts_control.core.parameters import MODEL_SPEC, ModelParameters, ROD_SPEC, RodParameters
from vts_control.nodes.cpu_latency import MAX_US
from vts_control.nodes.ros_params import build, declare
from vts_control.nodes.topics import normalize_namespace
from vts_sim_node.commands import WATCHDOG_TIMEOUT
from vts_sim_node.faults import fault_plan
from vts_sim_node.plant_config import AXIS_SPEC, BearingAxis, DRIVE_SPEC, DriveLimits, PlantConfig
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
    command_delay: float
    clock_master: bool
    followers: Tuple[str, ...]
    priority: int
    cpu_latency: int
    watchdog_timeout: float
    diagnostics_period: float
    autostart: bool
    initial_link_angle: float
    initial_bearing_position: float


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
        command_delay=_delay(node),
        clock_master=declare(node, 'lockstep.clock_master', True,
                             'publish /clock and step the followers (false: follow /clock)'),
        followers=tuple(normalize_namespace(n) for n in declare(
            node, 'lockstep.followers', [''], 'namespaces of the simulated actuators that '
            'step with this clock master ([""]: none)') if n),
        priority=declare(node, 'realtime.priority', 0, 'SCHED_FIFO priority of the real-time '
                         'stepping thread (0: normal scheduling; 1-99 needs rtprio rights)',
                         integer_range=[IntegerRange(from_value=0, to_value=99)]),
        cpu_latency=declare(node, 'realtime.cpu_latency', -1, "hold the CPUs' wake-up "
                            'latency at this many us while stepping in real time (Linux PM '
                            'QoS, root only; -1: leave it; vts up --cpu-latency holds it)',
                            integer_range=[IntegerRange(from_value=-1, to_value=MAX_US)]),
        watchdog_timeout=_positive(node, 'watchdog.timeout', WATCHDOG_TIMEOUT,
                                   'command age after which the current is zeroed [s]',
                                   1e-4, 10.0, read_only=False),
        diagnostics_period=_positive(node, 'diagnostics_period', 1.0,
                                     '/diagnostics period [s, sim time]', 0.01, 60.0),
        autostart=declare(node, 'autostart', True,
                          'start stepping once the command and state topics are matched'),
        initial_link_angle=declare(node, 'initial.link_angle', 0.0,
                                   'link (and drive) angle at start [rad]'),
        initial_bearing_position=declare(node, 'initial.bearing_position', 0.2,
                                         'bearing position = active rod length at start [m]'))
    period = 1.0 / settings.control_rate
    steps = round(period / plant.physics_step)
    # the plant integrates whole physics steps per period: a rest would run its time fast
    # or slow against the stamps (0.6 ms at 1 kHz: 1.2 ms of physics per 1 ms)
    if steps < 1 or abs(steps * plant.physics_step - period) > 1e-9 * period:
        raise ValueError(f'parameter physics_step = {plant.physics_step:g} s: must divide the '
                         f'control period 1 / control_rate = {period:g} s into whole steps')
    rod, start = plant.rod, settings.initial_bearing_position
    if not rod.min_bearing_position <= start <= rod.max_bearing_position:
        raise ValueError(f'parameter initial.bearing_position = {start:g} m: allowed range is '
                         f'[{rod.min_bearing_position:g}, {rod.max_bearing_position:g}] m '
                         f'(plant_rod.min/max_bearing_position)')
    if not math.isfinite(settings.initial_link_angle):
        raise ValueError(f'parameter initial.link_angle = {settings.initial_link_angle!r} '
                         f'rad: must be finite')
    return plant, encoders, settings


def _delay(node):
    """Declare ``lockstep.command_delay``: the command latency of the lock-step clock [s]."""
    value = declare(node, 'lockstep.command_delay', 1e-3,
                    'lock-step: a command stamped t takes effect at t + this delay [s] (the '
                    'driver applies the newest command at its next tick: one period in real '
                    'time); 0 applies it over the period it answers',
                    floating_point_range=[FloatingPointRange(from_value=0.0, to_value=1.0)])
    if not (math.isfinite(value) and value >= 0.0):
        raise ValueError(f'parameter lockstep.command_delay = {value!r}: must be finite and '
                         f'in [0, 1] s')
    return value


def _positive(node, name, default, description, low, high, read_only=True):
    return declare(node, name, default, description, read_only=read_only,
                   floating_point_range=[FloatingPointRange(from_value=low, to_value=high)])


FAULT_PARAMETERS = {
    'drop_windows': ([0.0, 0.0], 'no state is published in [start, end) [s, pairs; 0 0: none]'),
    'drop_burst': ([0, 1], 'drop COUNT consecutive states of every EVERY [COUNT, EVERY]'),
    'drop_probability': (0.0, 'probability that a state is lost [0, 1)'),
    'nan_at': ([-1.0], 'sim times whose state carries a NaN link position [s; negative: none]'),
    'ignore_windows': ([0.0, 0.0], 'commands answering states in [start, end) never reach the '
                       'plant: a stalled controller [s, pairs]'),
    'ignore_axes': (['drive', 'bearing'], 'the axes whose commands ignore_windows drops'),
    'late_burst': ([0, 1], 'commands of COUNT of every EVERY states take effect a period later'),
}


def declare_faults(node):
    """Declare the run-time ``faults.*`` parameters (none by default); return the FaultPlan."""
    values = {name: declare(node, f'faults.{name}', default, f'fault injection: {text}',
                            read_only=False)
              for name, (default, text) in FAULT_PARAMETERS.items()}
    return fault_plan(**values)


def fault_parameter_update(node, parameters):
    """
    Return the FaultPlan after setting ``parameters`` (None if no ``faults.*`` among them).

    Raises ValueError naming the parameter, the value and the rule if the plan is invalid.
    """
    changed = {p.name[len('faults.'):]: p.value for p in parameters
               if p.name.startswith('faults.')}
    if not changed:
        return None
    values = {name: node.get_parameter(f'faults.{name}').value for name in FAULT_PARAMETERS}
    return fault_plan(**{**values, **changed})
