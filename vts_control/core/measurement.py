"""
Validation of a joint state at the edge, before it reaches a control law (no rclpy).

A state for the controllers is a ``sensor_msgs/JointState`` with the joints ``link``,
``drive`` and ``bearing`` (any order, no duplicates), one position and one velocity per
joint, efforts with the drive torque, every used value finite and the bearing (bearing)
position inside the rod's range (eq. (11) divides by it). A state that fails is refused
with the field, the value and the limit; the caller counts it, reports it and drops it.
"""

import math
from typing import NamedTuple

from vts_control.core.errors import VtsError

JOINTS = ('link', 'drive', 'bearing')


class StateRejected(VtsError):
    """A joint state that must not reach a control law; the message names value and limit."""


class Measurement(NamedTuple):
    """Measured joint state (rad, rad/s; bearing in m, m/s; drive torque in N*m)."""

    link: float
    link_velocity: float
    drive: float
    drive_velocity: float
    bearing: float
    bearing_velocity: float
    drive_torque: float = 0.0


def check_joint_state(names, position, velocity, effort, bearing_range, need_torque=True):
    """
    Return the :class:`Measurement` of one joint state, or raise :class:`StateRejected`.

    ``bearing_range`` = (min, max) bearing position in m (the rod's active lengths), widened
    by 5 % so the encoder resolution at the end stops never trips it.
    """
    index = {}
    for i, name in enumerate(names):
        if name in index:
            raise StateRejected(f'name {name!r} appears twice in {list(names)!r}')
        index[name] = i
    missing = [joint for joint in JOINTS if joint not in index]
    if missing:
        raise StateRejected(f'name = {list(names)!r}: joint {missing[0]!r} is missing')
    count = len(names)
    for field, values in (('position', position), ('velocity', velocity)):
        if len(values) != count:
            raise StateRejected(f'{field} has {len(values)} values for {count} joints')
    if need_torque and len(effort) != count:
        raise StateRejected(f'effort has {len(effort)} values for {count} joints')
    values = []
    for joint in JOINTS:
        i = index[joint]
        for field, array in (('position', position), ('velocity', velocity)):
            value = float(array[i])
            if not math.isfinite(value):
                raise StateRejected(f'{field}[{joint!r}] = {value!r} is not finite')
            values.append(value)
    torque = float(effort[index['drive']]) if need_torque else 0.0
    if not math.isfinite(torque):
        raise StateRejected(f"effort['drive'] = {torque!r} is not finite")
    low, high = bearing_range
    margin = 0.05 * (high - low)
    if not low - margin <= values[4] <= high + margin:
        raise StateRejected(f"position['bearing'] = {values[4]!r} m is outside the rod's "
                            f'range [{low:g}, {high:g}] m')
    return Measurement(*values, torque)
