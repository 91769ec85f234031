"""
The link controller's preview as the stiffness controller reads it (see :mod:`.plan_publisher`).

Both messages become a :class:`~vts_control.core.preview.PlannedReference`; its checks
(:func:`~vts_control.core.preview.check_preview`) run when the scheduler takes it. A message
that does not have the layout is refused here with what is wrong.
"""

import math

from rclpy.serialization import deserialize_message
from trajectory_msgs.msg import JointTrajectory
from vts_control.core.errors import PreviewError
from vts_control.core.preview import PlannedReference
from vts_control.nodes.messages import NANOSECONDS, stamp_to_ns
from vts_control.nodes.plan_cdr import MAX_POINTS, regular_points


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
    return _plan(list(msg.joint_names), stamp_to_ns(msg.header.stamp),
                 [len(point.positions) for point in msg.points],
                 [point.positions[0] if len(point.positions) else math.nan
                  for point in msg.points],
                 [point.time_from_start.sec * NANOSECONDS + point.time_from_start.nanosec
                  for point in msg.points])


def plan_from_point_bytes(data):
    """
    Return the plan of a serialized ``link_plan`` JointTrajectory (raises PreviewError).

    The link controller's layout is read as one numpy record array (:mod:`.plan_cdr`: rclpy
    would hold the GIL 1.7 ms); any other layout goes through rclpy.
    """
    regular = regular_points(data)
    if regular is not None:
        return _plan(*regular)
    try:
        msg = deserialize_message(data, JointTrajectory)
    except Exception as error:   # noqa: B902 - rclpy raises RMWError and others
        raise PreviewError('link_plan', f'{len(data)} bytes',
                           f'not a trajectory_msgs/JointTrajectory ({type(error).__name__})'
                           ) from None
    return plan_from_points(msg)


def _plan(joint_names, start, counts, positions, offsets):
    """Check the fields of a ``link_plan`` (start and offsets in ns); return its plan."""
    if joint_names != ['link']:
        raise PreviewError('joint_names', joint_names, "must be ['link']")
    if not 2 <= len(counts) <= MAX_POINTS:
        raise PreviewError('points', len(counts), f'need 2 to {MAX_POINTS}')
    for i, count in enumerate(counts):
        if count != 1:
            raise PreviewError(f'points[{i}].positions', count, 'need 1 value')
    return PlannedReference(times=tuple((start + offset) / NANOSECONDS for offset in offsets),
                            positions=tuple(float(p) for p in positions))
