"""
The link controller's preview as the stiffness controller reads it (see :mod:`.plan_publisher`).

Both messages become a :class:`~vts_control.core.preview.PlannedReference`; its checks
(:func:`~vts_control.core.preview.check_preview`) run when the scheduler takes it. A message
that does not have the layout is refused here with what is wrong.
"""

import math
import struct

import numpy as np
from rclpy.serialization import deserialize_message
from trajectory_msgs.msg import JointTrajectory
from vts_control.core.errors import PreviewError
from vts_control.core.preview import PlannedReference
from vts_control.nodes.cdr import CdrError, header_strings, padding
from vts_control.nodes.messages import NANOSECONDS, stamp_to_ns

MAX_POINTS = 10000
#: one JointTrajectoryPoint of one position and no other values, at a body offset 4 mod 8
POINT = np.dtype([('count', '<u4'), ('position', '<f8'), ('empty', '<u4', 3),
                  ('sec', '<i4'), ('nanosec', '<u4')])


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

    rclpy takes 1.7 ms to turn the link controller's 201 points into Python objects, with
    the GIL held (in composed mode the 1 kHz thread waits meanwhile). Its layout (little
    endian, each point one position and no other values) is read as one numpy record
    array instead; any other layout goes through rclpy.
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


def regular_points(data):
    """Return the fields :func:`_plan` takes from bytes of the regular layout, else None."""
    if len(data) < 12 or data[:2] != b'\x00\x01':
        return None
    try:
        _, names, end = header_strings(data, '<')
        body = end - 4 + padding(end - 4, 4)            # the points' count, after the header
        (count,) = struct.unpack_from('<I', data, body + 4)
    except (CdrError, struct.error):
        return None
    first = body + 4                                 # body offset of the first point
    if first % 8 != 4 or not 2 <= count <= MAX_POINTS or (
            4 + first + POINT.itemsize * count > len(data)):
        return None
    points = np.frombuffer(data, POINT, count, 4 + first)
    if (points['count'] != 1).any() or points['empty'].any():
        return None
    sec, nanosec = struct.unpack_from('<iI', data, 4)
    offsets = points['sec'].astype(np.int64) * NANOSECONDS + points['nanosec']
    return (list(names), sec * NANOSECONDS + nanosec, points['count'].tolist(),
            points['position'].tolist(), offsets.tolist())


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
