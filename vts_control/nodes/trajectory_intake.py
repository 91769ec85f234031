"""
Trajectory commands off the 1 kHz path: size-limited, parsed and spline-built on a worker.

Both command topics arrive as bytes (``raw=True``). In real time a worker thread
deserializes and validates each one (:mod:`vts_control.core.trajectory_commands`; a
10,000-point trajectory's spline takes about half a second to build), and the link
controller applies the result at the next joint state it answers, so no state waits for a
parser. The GIL switch interval is shortened so the worker cannot hold the 1 kHz path for
more than a fraction of a period. In lock-step the clock waits for the controller anyway,
and parsing inline keeps runs repeatable, so commands are parsed on arrival there.
"""

from concurrent.futures import ThreadPoolExecutor
import json
import sys

from builtin_interfaces.msg import Duration
from rclpy.qos import DurabilityPolicy, QoSProfile
from rclpy.serialization import deserialize_message
from std_msgs.msg import String
from trajectory_msgs.msg import JointTrajectory, JointTrajectoryPoint
from vts_control.core.trajectory_commands import (
    CommandRejected, MultisineCommand, parse_multisine, parse_sampled, SplineCommand,
    StopCommand)
from vts_control.nodes import topics
from vts_control.nodes.messages import NANOSECONDS, stamp_from_ns, stamp_to_ns

SWITCH_INTERVAL_S = 2e-4
LATCHED = QoSProfile(depth=1, durability=DurabilityPolicy.TRANSIENT_LOCAL)
MAX_TRAJECTORY_BYTES = 4 << 20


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
    """Deserialize a trajectory_msgs/JointTrajectory and validate it; build its spline."""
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
    return command, f'trajectory of {len(command.times)} points'


def echo_document(command, start):
    """Return the JSON document that restores ``command`` (a multisine started at ``start``)."""
    document = {'components': [{'amplitude_rad': c.amplitude, 'frequency': c.frequency,
                                'phase_rad': c.phase} for c in command.multisine.components],
                'offset_rad': command.multisine.offset, 'start': start,
                'ramp': command.ramp, 'duration': command.duration}
    return json.dumps(document)


def echo_trajectory(command, start):
    """Return the JointTrajectory that restores a sampled ``command`` started at ``start``."""
    msg = JointTrajectory(joint_names=['link'])
    msg.header.stamp = stamp_from_ns(int(round(start * NANOSECONDS)))
    msg.points = [JointTrajectoryPoint(positions=[p], time_from_start=Duration(
        sec=int(t), nanosec=int(round((t - int(t)) * NANOSECONDS)) % NANOSECONDS))
        for t, p in zip(command.times, command.positions)]
    return msg


class TrajectoryIntake:
    """Takes the two command topics; hands validated commands to ``apply(command, what)``."""

    def __init__(self, node, limits, apply, respond):
        """Subscribe on ``node`` (through its guard); real time until told lock-step."""
        self.node, self.limits, self.apply, self.respond = node, limits, apply, respond
        self.worker = None
        self.set_inline(False)
        self.done = []                  # finished futures, applied at the next state
        guard = node.guard
        guard.subscribe(String, topics.MULTISINE,
                        lambda data: self.submit(parse_multisine_bytes, data), 10)
        guard.subscribe(JointTrajectory, topics.TRAJECTORY,
                        lambda data: self.submit(parse_trajectory_bytes, data), 10,
                        max_bytes=MAX_TRAJECTORY_BYTES)
        self.accepted_pub = node.create_publisher(String, '~/accepted', LATCHED)
        self.accepted_trajectory_pub = node.create_publisher(
            JointTrajectory, '~/accepted_trajectory', LATCHED)

    def set_inline(self, inline):
        """Parse on arrival (lock-step) or on the worker thread (real time)."""
        if inline and self.worker is not None:
            self.worker.shutdown(wait=True)
            self.worker = None
        elif not inline and self.worker is None:
            self.worker = ThreadPoolExecutor(1, 'vts_trajectory_parser')
            sys.setswitchinterval(SWITCH_INTERVAL_S)

    def submit(self, parse, data):
        """Parse now (lock-step) or on the worker (real time)."""
        if self.worker is None:
            self._finish(parse, data)
        else:
            future = self.worker.submit(parse, data, self.limits)
            future.add_done_callback(self.done.append)     # list.append is atomic

    def _finish(self, parse, data):
        try:
            command, what = parse(data, self.limits)
        except CommandRejected as error:
            self.respond(False, str(error))
            return
        self.apply(command, what)

    def run_off_path(self, function):
        """Run ``function()`` on the worker (real time) or now (lock-step); errors reported."""
        if self.worker is None:
            function()
            return
        future = self.worker.submit(function)
        future.add_done_callback(lambda f: f.exception() is not None and self.done.append(f))

    def poll(self):
        """Apply the commands the worker has finished (call on each state)."""
        while self.done:
            future = self.done.pop(0)
            error = future.exception()
            if isinstance(error, CommandRejected):
                self.respond(False, str(error))
            elif error is not None:
                self.node.guard.failed('trajectory parsing', error)
            else:
                self.apply(*future.result())

    def echo(self, command, start):
        """Publish what restores ``command`` after a restart (``~/accepted*``, latched)."""
        if isinstance(command, MultisineCommand):
            self.accepted_pub.publish(String(data=echo_document(command, start)))
        elif isinstance(command, StopCommand):
            self.accepted_pub.publish(String(data=json.dumps({'stop': True, 'ramp': 0.0})))
        elif isinstance(command, SplineCommand):
            publish = self.accepted_trajectory_pub.publish
            if self.worker is None:
                publish(echo_trajectory(command, start))
            else:
                self.worker.submit(lambda: publish(echo_trajectory(command, start)))

    def close(self):
        """Stop the worker."""
        if self.worker is not None:
            self.worker.shutdown(wait=False, cancel_futures=True)
