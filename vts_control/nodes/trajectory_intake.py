"""
Trajectory commands off the 1 kHz path: size-limited, parsed and spline-built elsewhere.

Both command topics arrive as bytes (``raw=True``), size-checked by the guard. In real time
a worker *process* deserializes and validates each one (:mod:`vts_control.core.
trajectory_commands`) and builds its spline and its restore echo: a thread would not do,
since deserializing 10,000 points and building their spline are long C calls that hold the
GIL (tens of milliseconds, measured) and would stop the 1 kHz path with them. The result
comes back as a few buffers, and the link controller applies it at the next state it
answers. In lock-step the clock waits for the controller anyway, and parsing inline keeps
runs repeatable, so commands are parsed on arrival there.
"""

from concurrent.futures import ProcessPoolExecutor, ThreadPoolExecutor
from dataclasses import replace
import json
import multiprocessing
import struct
import time

from builtin_interfaces.msg import Duration
from rclpy.qos import DurabilityPolicy, QoSProfile
from rclpy.serialization import deserialize_message, serialize_message
from std_msgs.msg import String
from trajectory_msgs.msg import JointTrajectory, JointTrajectoryPoint
from vts_control.core.sampled_trajectory import parse_sampled
from vts_control.core.trajectory_commands import (
    CommandRejected, MultisineCommand, parse_multisine, SplineCommand, StopCommand)
from vts_control.nodes import topics
from vts_control.nodes.messages import NANOSECONDS, stamp_to_ns
from vts_control.nodes.resume import read_resume, ResumeError
from vts_control.nodes.scheduling import normal_scheduling, short_gil_switch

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


def _start_worker():
    """Create the parsing pool and spawn its process (on the thread that calls this)."""
    pool = ProcessPoolExecutor(1, multiprocessing.get_context('spawn'),
                               initializer=normal_scheduling)
    pool.submit(int)                   # the process is spawned at the first task
    return pool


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
    msg.points = [JointTrajectoryPoint(positions=[float(p)], time_from_start=Duration(
        sec=int(t), nanosec=int(round((t - int(t)) * NANOSECONDS)) % NANOSECONDS))
        for t, p in zip(command.times.tolist(), command.positions.tolist())]
    return msg


def stamped(serialized, start):
    """Return a serialized message with its header stamp (the first field) set to ``start``."""
    order = '<' if serialized[1] == 1 else '>'
    sec, nanosec = divmod(int(round(start * NANOSECONDS)), NANOSECONDS)
    return serialized[:4] + struct.pack(order + 'iI', sec, nanosec) + serialized[12:]


class TrajectoryIntake:
    """Takes the two command topics; hands validated commands to ``apply(command, what)``."""

    def __init__(self, node, limits, apply, respond, lockstep):
        """
        Subscribe on ``node`` (through its guard).

        ``lockstep()`` asks the graph whether it runs in lock-step now; it is asked at each
        command, so that one sent right after start-up is not parsed the real-time way.
        """
        self.node, self.limits, self.apply, self.respond = node, limits, apply, respond
        self.lockstep = lockstep
        self.worker, self.inline = None, False
        # small work off the path; like the worker process, on normal scheduling
        self.chores = ThreadPoolExecutor(1, 'vts_intake_chores', initializer=normal_scheduling)
        self.done = []                  # finished futures, applied at the next state
        guard = node.guard
        self.path_max = 0.0      # s: the longest a command kept the node's thread (window)
        self.parsers = {topics.MULTISINE: parse_multisine_bytes,     # also for resume files
                        topics.TRAJECTORY: parse_trajectory_bytes}
        guard.subscribe(String, topics.MULTISINE,
                        lambda data: self.submit(self.parsers[topics.MULTISINE], data), 10)
        guard.subscribe(JointTrajectory, topics.TRAJECTORY,
                        lambda data: self.submit(self.parsers[topics.TRAJECTORY], data), 10,
                        max_bytes=MAX_TRAJECTORY_BYTES)
        self.accepted_pub = node.create_publisher(String, '~/accepted', LATCHED)
        self.accepted_trajectory_pub = node.create_publisher(
            JointTrajectory, '~/accepted_trajectory', LATCHED)

    def set_inline(self, inline):
        """Parse on arrival (lock-step) or in the worker process (real time)."""
        self.inline = inline
        if inline and self.worker is not None:
            self.worker.result().shutdown(wait=True, cancel_futures=True)
            self.worker = None

    def warm(self):
        """
        Start the worker process now (real time), not at the first command.

        The chores thread (normal scheduling) creates the pool: its resource tracker and its
        worker are processes that inherit the scheduling of the thread that starts them, and
        a Python start-up on SCHED_FIFO keeps a core from every normal thread until it is
        done. Created on the 1 kHz thread, the tracker ran at SCHED_FIFO 49 (seen with chrt).
        """
        if not self.inline and self.worker is None:
            short_gil_switch()             # the chores thread must not hold the 1 kHz path
            self.worker = self.chores.submit(_start_worker)

    def submit(self, parse, data):
        """Parse now (lock-step) or in the worker process (real time)."""
        if self.inline or self.lockstep():
            self._finish(parse, data)
            return
        began = time.perf_counter()
        self.warm()
        future = self.worker.result().submit(parse, bytes(data), self.limits)
        future.add_done_callback(self.done.append)     # list.append is atomic
        self.path_max = max(self.path_max, time.perf_counter() - began)

    def resume(self, path):
        """Take the command of a resume file (:mod:`vts_control.nodes.resume`; '': none) now."""
        if not path:
            return
        try:
            topic, data = read_resume(path)
        except ResumeError as error:
            self.respond(False, f'resume_file: {error}')
            return
        self._finish(self.parsers[topic], data)

    def _finish(self, parse, data):
        try:
            command, what = parse(data, self.limits)
        except CommandRejected as error:
            self.respond(False, str(error))
            return
        self.apply(command, what)

    def run_off_path(self, function):
        """Run ``function()`` on a helper thread (real time) or now (lock-step)."""
        if self.inline:
            function()
            return
        future = self.chores.submit(function)
        future.add_done_callback(lambda f: f.exception() is not None and self.done.append(f))

    def poll(self):
        """Apply the commands the worker has finished (call on each state)."""
        if not self.done:
            return
        began = time.perf_counter()
        self._apply_done()
        self.path_max = max(self.path_max, time.perf_counter() - began)

    def take_path_max(self):
        """Return (s) and restart the longest time a command kept the 1 kHz thread."""
        longest, self.path_max = self.path_max, 0.0
        return longest

    def _apply_done(self):
        while self.done:
            future = self.done.pop(0)
            error = future.exception()
            if isinstance(error, CommandRejected):
                self.respond(False, str(error))
            elif error is not None:
                self.node.guard.failed('trajectory parsing', error)
            elif future.result() is not None:
                self.apply(*future.result())

    def echo(self, command, start):
        """Publish what restores ``command`` after a restart (``~/accepted*``, latched)."""
        if isinstance(command, MultisineCommand):
            self.accepted_pub.publish(String(data=echo_document(command, start)))
        elif isinstance(command, StopCommand):
            self.accepted_pub.publish(String(data=json.dumps({'stop': True, 'ramp': 0.0})))
        elif isinstance(command, SplineCommand) and command.echo:
            publish = self.accepted_trajectory_pub.publish      # up to 480 kB: off the path
            self.run_off_path(lambda: publish(stamped(command.echo, start)))

    def close(self):
        """Stop the workers."""
        if self.worker is not None:
            self.worker.result().shutdown(wait=True, cancel_futures=True)
        self.chores.shutdown(wait=True, cancel_futures=True)
