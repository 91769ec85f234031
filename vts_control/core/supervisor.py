"""
The safety supervisor of the link controller: RUN, HOLD and FAULT (no rclpy).

Every accepted joint state is checked against limits on the tracking error, the link angle
and the link velocity. Beyond any of them the supervisor goes to FAULT on that very state:
the drive is put on the controller's damped hold (within one period) and stays there until
``reset()`` and a new command. HOLD is the state before the first command and after a reset:
the controller holds the measured motion. A gap in the states longer than a few periods
asks the controller to re-enter bumplessly from the measured motion, as at
start; it is not a fault (real time loses states now and then). The gap limit is the link
controller's (``gains.gap_limit``): the one its observer bridges.
"""

from dataclasses import dataclass
import math

from vts_control.core.parameters import ParameterSpec, validate_fields

RUN, HOLD, FAULT = 'run', 'hold', 'fault'

LIMIT_SPEC = {
    'max_tracking_error': ParameterSpec(
        math.radians(5.0), 'rad', 1e-4, 1.0, 'tracking error beyond which the drive faults'),
    'max_link_angle': ParameterSpec(
        math.radians(62.0), 'rad', 0.01, math.pi, 'link angle beyond which the drive faults '
        '(commands are limited to 60 deg)'),
    'max_link_velocity': ParameterSpec(
        12.0, 'rad/s', 0.01, 100.0, 'link speed beyond which the drive faults '
        '(commands are limited to 10 rad/s)'),
}


@dataclass(frozen=True)
class SupervisorLimits:
    """Limits of the supervisor (see :data:`LIMIT_SPEC`)."""

    max_tracking_error: float = LIMIT_SPEC['max_tracking_error'].default
    max_link_angle: float = LIMIT_SPEC['max_link_angle'].default
    max_link_velocity: float = LIMIT_SPEC['max_link_velocity'].default

    def __post_init__(self):
        """Validate against :data:`LIMIT_SPEC`."""
        validate_fields(self, LIMIT_SPEC)


class Supervisor:
    """The mode machine of the module docstring."""

    def __init__(self, limits=SupervisorLimits()):
        """Start in HOLD, without a previous state."""
        self.limits = limits
        self.mode, self.reason = HOLD, 'no command yet'
        self.last_time = None
        self.faults = 0
        self.fault_time = None

    def violation(self, link, link_velocity, tracking_error):
        """Return why a state breaks a limit ('' if it does not); angles in rad."""
        lim = self.limits
        if abs(link) > lim.max_link_angle:
            return (f'link angle {math.degrees(link):.2f} deg beyond the limit '
                    f'{math.degrees(lim.max_link_angle):.1f} deg')
        if abs(link_velocity) > lim.max_link_velocity:
            return (f'link velocity {link_velocity:.2f} rad/s beyond the limit '
                    f'{lim.max_link_velocity:g} rad/s')
        if self.mode == RUN and abs(tracking_error) > lim.max_tracking_error:
            return (f'tracking error {math.degrees(tracking_error):.2f} deg beyond the limit '
                    f'{math.degrees(lim.max_tracking_error):.2f} deg')
        return ''

    def gap(self, t, gap_limit):
        """Tell whether a state at time t (s) follows a gap longer than ``gap_limit`` (s)."""
        gap = self.last_time is None or t - self.last_time > gap_limit + 1e-9
        self.last_time = t
        return gap

    def judge(self, t, link, link_velocity, tracking_error):
        """Judge one state (time s, link rad, rad/s, error rad); return the mode."""
        if self.mode != FAULT:
            reason = self.violation(link, link_velocity, tracking_error)
            if reason:
                self.mode, self.reason = FAULT, reason
                self.faults += 1
                self.fault_time = t
        return self.mode

    def command_accepted(self):
        """Go from HOLD to RUN on a new command (FAULT refuses commands: :meth:`accepts`)."""
        if self.mode == HOLD:
            self.mode, self.reason = RUN, 'tracking'

    def accepts(self):
        """Return '' if a new command may be accepted now, else why not."""
        if self.mode == FAULT:
            return f'in fault ({self.reason}): call ~/reset first'
        return ''

    def reset(self):
        """Leave FAULT for HOLD (re-entered from the measured motion); return a message."""
        if self.mode != FAULT:
            return False, f'not in fault (mode {self.mode})'
        self.mode, self.reason = HOLD, 'reset: holding, waiting for a new command'
        self.last_time = None            # the next state re-enters the reference
        return True, 'fault cleared: holding the measured motion; send a new command'


BEARING_LIMIT_SPEC = {
    'max_bearing_error': ParameterSpec(
        0.03, 'm', 1e-4, 1.0, 'bearing position error beyond which the bearing faults'),
    'max_bearing_velocity': ParameterSpec(
        0.6, 'm/s', 1e-3, 10.0, 'bearing speed beyond which the bearing faults (the setpoint '
        'moves at most pid.rate_limit)'),
}


@dataclass(frozen=True)
class BearingLimits:
    """Limits of the stiffness controller's supervisor (see :data:`BEARING_LIMIT_SPEC`)."""

    max_bearing_error: float = BEARING_LIMIT_SPEC['max_bearing_error'].default
    max_bearing_velocity: float = BEARING_LIMIT_SPEC['max_bearing_velocity'].default

    def __post_init__(self):
        """Validate against :data:`BEARING_LIMIT_SPEC`."""
        validate_fields(self, BEARING_LIMIT_SPEC)


def bearing_violation(limits, error, velocity):
    """Return why the bearing breaks a limit ('' if it does not); m, m/s."""
    if abs(error) > limits.max_bearing_error:
        return (f'bearing error {1e3 * error:.1f} mm beyond the limit '
                f'{1e3 * limits.max_bearing_error:.1f} mm')
    if abs(velocity) > limits.max_bearing_velocity:
        return (f'bearing velocity {velocity:.3f} m/s beyond the limit '
                f'{limits.max_bearing_velocity:g} m/s')
    return ''
