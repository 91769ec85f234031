"""
``link_plan`` (trajectory_msgs/JointTrajectory, joint ``link``) as CDR bytes, both ways.

rclpy turns the 201 points of a plan into Python objects (or back) in one C call that holds
the GIL: 1.4-4.7 ms to publish one, 1.7 ms to take one (measured), while the 1 kHz path of
the same process waits. The plan's layout is regular: little endian, an empty frame_id,
the one joint name, then points of one position, no velocities, accelerations or efforts,
and their time_from_start. From the points' count on, each point is 32 bytes (uint32
count = 1, float64 position, three uint32 counts = 0, int32 sec, uint32 nanosec), the
position aligned to 8 when the point starts 4 past a multiple of 8 of the body, which it
does after the one name. So both ends read and write the points as one numpy record
array. Bytes of any other layout are not read here (``regular_points`` returns None).
"""

import struct

import numpy as np
from vts_control.nodes.cdr import (CdrError, header_strings, JointStateEncoder,
                                   LITTLE_ENDIAN_HEADER, NANOSECONDS, padding)

MAX_POINTS = 10000
#: one point of one position and no other values, starting at a body offset of 4 mod 8
POINT = np.dtype([('count', '<u4'), ('position', '<f8'), ('empty', '<u4', 3),
                  ('sec', '<i4'), ('nanosec', '<u4')])
#: frame_id '' and joint_names ['link'] (the header after the stamp), padded to 4
NAMES = JointStateEncoder(['link']).prefix
NAMES += b'\0' * padding(8 + len(NAMES), 4)


def encode_plan(start_ns, offsets, positions):
    """
    Return the serialized plan: stamp ``start_ns`` (int), points at ``offsets`` s after it.

    Each offset (>= 0) becomes whole seconds and rounded nanoseconds, as
    ``builtin_interfaces/Duration`` takes it.
    """
    offsets = np.asarray(offsets, dtype=float)
    points = np.zeros(offsets.size, POINT)
    points['count'] = 1
    points['position'] = positions
    # rounded first, then split: an offset a hair under a second is (s + 1, 0), not (s, 1e9)
    points['sec'], points['nanosec'] = np.divmod(
        np.round(offsets * NANOSECONDS).astype(np.int64), NANOSECONDS)
    sec, nanosec = divmod(int(start_ns), NANOSECONDS)
    return b''.join((LITTLE_ENDIAN_HEADER, struct.pack('<iI', sec, nanosec), NAMES,
                     struct.pack('<I', offsets.size), points.tobytes()))


def regular_points(data):
    """
    Read bytes of the regular layout; return None for any other (or for no message at all).

    Returns (joint names, stamp in ns, position counts, positions, offsets in ns), as lists.
    """
    if len(data) < 12 or data[:2] != b'\x00\x01':
        return None
    try:
        _, names, end = header_strings(data, '<')
        body = end - 4 + padding(end - 4, 4)          # the points' count, after the header
        (count,) = struct.unpack_from('<I', data, body + 4)
    except (CdrError, struct.error):
        return None
    first = body + 4                                  # body offset of the first point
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
