"""
Trajectory commands off the 1 kHz path: size-limited, parsed and spline-built elsewhere.

Both command topics arrive as bytes (``raw=True``), size-checked by the guard. In real time
a worker *process* (:mod:`.intake_worker`) deserializes and validates each one
(:mod:`.command_bytes`) and builds its spline and its restore echo: a thread would not do,
since deserializing 10,000 points and building their spline are long C calls that hold the
GIL (tens of milliseconds, measured) and would stop the 1 kHz path with them. The spline
comes back as a few buffers, and the link controller applies it at the next state it
answers; the echo of a sampled trajectory stays in the worker, which publishes it. In
lock-step the clock waits for the controller anyway, and parsing inline keeps
runs repeatable, so commands are parsed on arrival there.
"""

from concurrent.futures import ThreadPoolExecutor
import json
import time

from std_msgs.msg import String
from trajectory_msgs.msg import JointTrajectory
from vts_control.core.trajectory_commands import (
    CommandRejected, MultisineCommand, SplineCommand, StopCommand)
from vts_control.nodes import topics
from vts_control.nodes.command_bytes import (
    echo_document, parse_multisine_bytes, parse_trajectory_bytes, stamped)
from vts_control.nodes.intake_worker import (
    LATCHED, parse_trajectory_keeping_echo, publish_echo, start_worker)
from vts_control.nodes.resume import read_resume, ResumeError
from vts_control.nodes.scheduling import normal_scheduling, short_gil_switch

MAX_TRAJECTORY_BYTES = 4 << 20
WORKER_PARSERS = {topics.MULTISINE: parse_multisine_bytes,
                  topics.TRAJECTORY: parse_trajectory_keeping_echo}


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
                        lambda data: self.submit(topics.MULTISINE, data), 10)
        guard.subscribe(JointTrajectory, topics.TRAJECTORY,
                        lambda data: self.submit(topics.TRAJECTORY, data), 10,
                        max_bytes=MAX_TRAJECTORY_BYTES)
        self.accepted_pub = node.create_publisher(String, '~/accepted', LATCHED)
        self.echo_pub = None     # lock-step's ~/accepted_trajectory (real time: the worker's)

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
            node = self.node
            self.worker = self.chores.submit(
                start_worker, node.resolve_topic_name('~/accepted_trajectory'),
                node.context.get_domain_id(), node.get_namespace(), node.get_name())

    def submit(self, topic, data):
        """Parse now (lock-step) or in the worker process (real time)."""
        if self.inline or self.lockstep():
            self._finish(self.parsers[topic], data)
            return
        began = time.perf_counter()
        self.warm()
        parse = WORKER_PARSERS[topic]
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
                self.node.guard.failed('trajectory intake', error)
            elif future.result() is not None:
                self.apply(*future.result())

    def echo(self, command, start):
        """Publish what restores ``command`` after a restart (``~/accepted*``, latched)."""
        if isinstance(command, MultisineCommand):
            self.accepted_pub.publish(String(data=echo_document(command, start)))
        elif isinstance(command, StopCommand):
            self.accepted_pub.publish(String(data=json.dumps({'stop': True, 'ramp': 0.0})))
        elif isinstance(command, SplineCommand) and command.echo is not None:
            self._echo_trajectory(command.echo, start)

    def _echo_trajectory(self, echo, start):
        """Lock-step: publish the echo here; real time: in the worker (it may hold it)."""
        if isinstance(echo, bytes) and (self.inline or self.lockstep()):
            if self.echo_pub is None:
                self.echo_pub = self.node.create_publisher(
                    JointTrajectory, '~/accepted_trajectory', LATCHED)
            self.echo_pub.publish(stamped(echo, start))
            return
        self.warm()
        future = self.worker.result().submit(publish_echo, echo, start)
        future.add_done_callback(lambda f: f.exception() is not None and self.done.append(f))

    def close(self):
        """Stop the workers."""
        if self.worker is not None:
            self.worker.result().shutdown(wait=True, cancel_futures=True)
        self.chores.shutdown(wait=True, cancel_futures=True)
