"""
A sampled link trajectory (the content of a JointTrajectory): validation (no ROS types).

Times from start and positions for joint ``link``, optional velocities/accelerations, each
checked against :class:`~vts_control.core.trajectory_commands.CommandLimits`, then
interpolated by a quintic spline whose peak velocity and acceleration are checked too. Every
error names the point, the field, the value and the limit.
"""

import numpy as np
from vts_control.core.reference import SplineTrajectory
from vts_control.core.trajectory_commands import (
    checked_number, CommandLimits, CommandRejected, SplineCommand)


def parse_sampled(joint_names, times, positions, velocities=(), accelerations=(),
                  limits=CommandLimits(), ramp=None, start=None):
    """Validate a sampled link trajectory (JointTrajectory content) and return the command."""
    names = list(joint_names)
    if names != ['link']:
        raise CommandRejected(f"joint_names = {names!r}: expected ['link']")
    count = len(times)
    if count < 2:
        raise CommandRejected(f'points: {count} given, at least 2 are needed')
    if count > limits.max_points:
        raise CommandRejected(f'points: {count} given, at most {limits.max_points} allowed')
    if len(positions) != count:
        raise CommandRejected(f'positions: {len(positions)} values for {count} points')
    times = [checked_number(t, f'points[{i}].time_from_start', 's') for i, t in enumerate(times)]
    positions = [checked_number(p, f'points[{i}].positions[0]', 'rad')
                 for i, p in enumerate(positions)]
    if times[0] < 0.0:
        raise CommandRejected(f'points[0].time_from_start = {times[0]:g} s: must be >= 0')
    for i in range(1, count):
        if not times[i] > times[i - 1]:
            raise CommandRejected(f'points[{i}].time_from_start = {times[i]:g} s: times must '
                                  f'increase (previous {times[i - 1]:g} s)')
    for i, p in enumerate(positions):
        if abs(p) > limits.position:
            raise CommandRejected(f'points[{i}].positions[0] = {p:g} rad exceeds the joint '
                                  f'limit {limits.position:.4g} rad')
    for field, values, limit in (('velocities', velocities, limits.velocity),
                                 ('accelerations', accelerations, limits.acceleration)):
        for i, value in enumerate(values):
            value = checked_number(value, f'points[{i}].{field}[0]', 'SI')
            if abs(value) > limit:
                raise CommandRejected(f'points[{i}].{field}[0] = {value:g} exceeds the limit '
                                      f'{limit:g}')
    spline = SplineTrajectory(times, positions, 0.0)
    command = SplineCommand(np.array(times), np.array(positions),
                            limits.default_ramp if ramp is None else ramp, spline, start)
    _, derivatives = spline.sample()
    for k, (field, limit) in enumerate((('velocity', limits.velocity),
                                        ('acceleration', limits.acceleration)), start=1):
        peak = float(np.max(np.abs(derivatives[k])))
        if not peak <= limit:
            raise CommandRejected(f'{field}: the interpolated trajectory reaches {peak:.3g}, '
                                  f'above the limit {limit:g}')
    return command
