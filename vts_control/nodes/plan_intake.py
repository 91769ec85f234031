"""
The link controller's preview as the stiffness controller reads it (see :mod:`.plan_publisher`).

Both messages become a :class:`~vts_control.core.preview.PlannedReference`; its checks
(:func:`~vts_control.core.preview.check_preview`) run when the scheduler takes it. A message
that does not have the layout is refused here with what is wrong.
"""

import math

from vts_control.core.errors import PreviewError
from vts_control.core.preview import PlannedReference
from vts_control.nodes.messages import NANOSECONDS, stamp_to_ns

MAX_POINTS = 10000


def plan_from_tones(msg):
    """Return the plan of a ``link_plan/tones`` JointState (raises PreviewError)."""
    names = list(msg.name)
    if names[-2:] != ['ramp', 'duration'] or not all(
            name == f'tone_{i}' for i, name in enumerate(names[:-2])):
        raise PreviewError('name', names, "must be ['tone_0', ..., 'ramp', 'duration']")
    count = len(names)
    if len(msg.position) != count or len(msg.velocity) != count:
        raise PreviewError('position/velocity', (len(msg.position), len(msg.velocity)),
                           f'need {count} values each')
    tones = tuple((float(f), float(a)) for f, a in zip(msg.position[:-2], msg.velocity[:-2]))
    duration = float(msg.position[-1])
    return PlannedReference(tones=tones, start=stamp_to_ns(msg.header.stamp) / NANOSECONDS,
                            ramp=float(msg.position[-2]),
                            duration=duration if not math.isnan(duration) else math.inf)


def plan_from_points(msg):
    """Return the plan of a ``link_plan`` JointTrajectory (raises PreviewError)."""
    if list(msg.joint_names) != ['link']:
        raise PreviewError('joint_names', list(msg.joint_names), "must be ['link']")
    if not 2 <= len(msg.points) <= MAX_POINTS:
        raise PreviewError('points', len(msg.points), f'need 2 to {MAX_POINTS}')
    start = stamp_to_ns(msg.header.stamp)
    times, positions = [], []
    for i, point in enumerate(msg.points):
        if len(point.positions) != 1:
            raise PreviewError(f'points[{i}].positions', len(point.positions), 'need 1 value')
        offset = point.time_from_start.sec * NANOSECONDS + point.time_from_start.nanosec
        times.append((start + offset) / NANOSECONDS)
        positions.append(float(point.positions[0]))
    return PlannedReference(times=tuple(times), positions=tuple(positions))
