"""
The two trajectory command topics, from bytes to commands, and the echoes that restore them.

Pure functions of the serialized messages (no node): the link controller runs them inline in
lock-step and in its worker process in real time (:mod:`.intake_worker`).
"""

from dataclasses import replace
import json
import struct

from rclpy.serialization import deserialize_message, serialize_message
from std_msgs.msg import String
from trajectory_msgs.msg import JointTrajectory, JointTrajectoryPoint
from vts_control.core.sampled_trajectory import parse_sampled
from vts_control.core.trajectory_commands import CommandRejected, parse_multisine
from vts_control.nodes.messages import duration_from_s, NANOSECONDS, stamp_to_ns


def parse_multisine_bytes(data, limits):
    """Deserialize a std_msgs/String and parse its multisine document."""
    try:
        text = deserialize_message(data, String).data
    except Exception as error:   # noqa: B902 - rclpy raises RMWError and others
        raise CommandRejected(f'{len(data)} bytes are not a std_msgs/String '
                              f'({type(error).__name__})') from None
    command = parse_multisine(text, limits)
    return command, type(command).__name__.replace('Command', '').lower()


def parse_trajectory_bytes(data, limits):
    """Deserialize a JointTrajectory, validate it, build its spline and its echo."""
    try:
        msg = deserialize_message(data, JointTrajectory)
    except Exception as error:   # noqa: B902
        raise CommandRejected(f'{len(data)} bytes are not a trajectory_msgs/JointTrajectory '
                              f'({type(error).__name__})') from None
    if len(msg.points) > limits.max_points:
        raise CommandRejected(f'points: {len(msg.points)} given, at most {limits.max_points} '
                              f'allowed')
    for i, point in enumerate(msg.points):
        if len(point.positions) != 1:
            raise CommandRejected(f'points[{i}].positions has {len(point.positions)} values '
                                  f'for 1 joint')
    stamp = stamp_to_ns(msg.header.stamp)
    command = parse_sampled(
        msg.joint_names,
        [p.time_from_start.sec + p.time_from_start.nanosec * 1e-9 for p in msg.points],
        [p.positions[0] for p in msg.points],
        [p.velocities[0] for p in msg.points if len(p.velocities)],
        [p.accelerations[0] for p in msg.points if len(p.accelerations)],
        limits, start=stamp / NANOSECONDS if stamp else None)
    command = replace(command, echo=serialize_message(echo_trajectory(command)))
    return command, f'trajectory of {len(command.times)} points'


def echo_document(command, start):
    """Return the JSON document that restores ``command`` (a multisine started at ``start``)."""
    document = {'components': [{'amplitude_rad': c.amplitude, 'frequency': c.frequency,
                                'phase_rad': c.phase} for c in command.multisine.components],
                'offset_rad': command.multisine.offset, 'start': start,
                'ramp': command.ramp, 'duration': command.duration}
    return json.dumps(document)


def echo_trajectory(command):
    """Return the JointTrajectory of a sampled ``command`` (its stamp, the start, set later)."""
    msg = JointTrajectory(joint_names=['link'])
    msg.points = [JointTrajectoryPoint(positions=[float(p)], time_from_start=duration_from_s(t))
                  for t, p in zip(command.times.tolist(), command.positions.tolist())]
    return msg


def stamped(serialized, start):
    """Return a serialized message with its header stamp (the first field) set to ``start``."""
    order = '<' if serialized[1] == 1 else '>'
    sec, nanosec = divmod(int(round(start * NANOSECONDS)), NANOSECONDS)
    return serialized[:4] + struct.pack(order + 'iI', sec, nanosec) + serialized[12:]
