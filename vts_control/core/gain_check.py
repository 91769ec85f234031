"""
Live, validated gains: refuse any setting whose sampled, delayed loop is unstable somewhere.

:func:`validate_gains` designs the gain schedule (:mod:`vts_control.core.loop_design`) and
checks, at stiffnesses spread over the rod's range (eq. (11) between its end stops) and
between the schedule's grid points, the spectral radius of the closed-loop map
(:mod:`vts_control.core.loop_analysis`) of the running law and of the damped hold, with the
configured command delay and with ``delay_margin`` periods more. Any |z| >= 1 raises
:class:`~vts_control.core.errors.UnstableGainsError` naming the values that differ from the
reference gains, the stiffness, the delay and the pole magnitude.
"""

import math

from vts_control.core.classic_control import ClassicLaw
from vts_control.core.damped_hold import hold_gains
from vts_control.core.errors import UnstableGainsError
from vts_control.core.gains import LinkControlGains
from vts_control.core.loop_analysis import (
    classic_loop, hold_loop, observer_loop, pole_table, spectral_radius)
from vts_control.core.loop_design import design_schedule
from vts_control.core.rod import stiffness_range

CHECK_POINTS = 17
#: the state feedback row, in the order of the state (q_l, qdot_l, q_a, qdot_a)
FEEDBACK_NAMES = ('link_angle', 'link_velocity', 'drive_angle', 'drive_velocity')


def check_stiffnesses(rod, count=CHECK_POINTS):
    """Return ``count`` stiffnesses spread evenly in log K_s over the rod's range."""
    low, high = stiffness_range(rod)
    return [low * (high / low) ** (i / (count - 1)) for i in range(count)]


def loop_maps(model, stiffness, gains, delay, schedule, plant_delay):
    """Yield (what, closed-loop map) of the running law and of the damped hold."""
    h = gains.sample_period
    if gains.mode == 'observer':
        feedback, observer = schedule.at(stiffness)
        yield 'observer law', observer_loop(model, stiffness, h, delay, feedback, observer,
                                            plant_delay)
    else:
        yield 'classic law', classic_loop(model, stiffness, h, delay,
                                          ClassicLaw(model, gains), plant_delay)
    yield 'damped hold', hold_loop(model, stiffness, h, delay,
                                   hold_gains(model, stiffness, gains), plant_delay)


def validate_gains(model, rod, gains, delay=1e-3, reference=None):
    """
    Return the gain schedule of ``gains`` (None for ``classic``) or raise if any loop is unstable.

    ``reference`` (default: the default gains) is what the message compares against, so it
    names the offending values.
    """
    if not (math.isfinite(delay) and 0.0 <= delay <= 0.1):
        raise UnstableGainsError(f'delay = {delay!r} s is invalid: allowed range is [0, 0.1] s')
    schedule = design_schedule(model, rod, gains) if gains.mode == 'observer' else None
    late = delay + gains.delay_margin * gains.sample_period
    for stiffness in check_stiffnesses(rod):
        for plant_delay in sorted({delay, late}):
            for what, matrix in loop_maps(model, stiffness, gains, delay, schedule,
                                          plant_delay):
                radius = spectral_radius(matrix)
                if radius >= 1.0:
                    changed = gains.changed(reference or LinkControlGains()) or ['the gains']
                    raise UnstableGainsError(
                        f'{", ".join(changed)}: the {what} is unstable at K_s = '
                        f'{stiffness:.1f} N*m/rad with the commands {1e3 * plant_delay:g} ms '
                        f'late (delay {1e3 * delay:g} ms): closed-loop pole |z| = '
                        f'{radius:.4f}, must be < 1')
    return schedule


def describe_loop(model, rod, gains, stiffness, delay=1e-3, schedule=None):
    """
    Return the designed gains and the closed-loop poles at one stiffness (``vts gains``).

    The poles are (|z|, equivalent Hz, damping) of the running law and of the damped hold,
    with the configured delay and with ``delay_margin`` periods more.
    """
    if gains.mode == 'observer' and schedule is None:
        schedule = design_schedule(model, rod, gains)
    h = gains.sample_period
    report = {'mode': gains.mode, 'stiffness': stiffness, 'delay': delay, 'period': h,
              'hold_gains': dict(zip(('kp', 'kd', 'link_velocity_to_hold_point'),
                                     hold_gains(model, stiffness, gains)))}
    if schedule is not None:
        feedback, observer = schedule.at(stiffness)
        report['feedback'] = dict(zip(FEEDBACK_NAMES, feedback))
        report['kalman_gain'] = [observer[i:i + 2] for i in range(0, 12, 2)]
    else:
        law = ClassicLaw(model, gains)
        report['feedback'] = {'kp_link': law.kp_link, 'kd_link': law.kd_link,
                              'kp_drive': law.kp_drive, 'kd_drive': law.kd_drive}
    report['loops'] = []
    for plant_delay in sorted({delay, delay + gains.delay_margin * h}):
        for what, matrix in loop_maps(model, stiffness, gains, delay, schedule, plant_delay):
            report['loops'].append({'loop': what, 'plant_delay': plant_delay,
                                    'spectral_radius': spectral_radius(matrix),
                                    'poles': pole_table(matrix, h)})
    return report
