"""
Trajectory commands off the 1 kHz path: size-limited, parsed and spline-built elsewhere.

In real time the link controller's process never takes the command topics: its intake
process (:mod:`.intake_worker`) subscribes to them, checks, deserializes and validates each
message (:mod:`.command_bytes`), builds its spline, and sends the command (or why not) back
over a pipe; the controller applies it at the next state it answers. A process, not a
thread: deserializing 10,000 points and building their spline are long C calls that hold
the GIL (tens of milliseconds, measured), and even taking 1 MB off DDS on the controller's
executor thread made its commands late. The echo of a sampled trajectory stays in the
intake process, which publishes it. In lock-step the clock waits for the controller anyway,
and parsing inline keeps runs repeatable, so the controller subscribes (raw, size-checked
by its guard) and parses on arrival there.
"""

from concurrent.futures import ThreadPoolExecutor
import json
import multiprocessing
import threading
import time

from std_msgs.msg import String
from trajectory_msgs.msg import JointTrajectory
from vts_control.core.trajectory_commands import (
    CommandRejected, MultisineCommand, SplineCommand, StopCommand)
from vts_control.nodes import topics
from vts_control.nodes.command_bytes import (
    echo_document, parse_multisine_bytes, parse_trajectory_bytes, stamped)
from vts_control.nodes.fast_path import FastPath
from vts_control.nodes.intake_worker import (
    LATCHED, MAX_TRAJECTORY_BYTES, publish_echo, receive_pieces, set_limits, start_worker,
    stop_worker)
from vts_control.nodes.resume import HOLD, read_resume, ResumeError
from vts_control.nodes.scheduling import normal_scheduling, short_gil_switch

PARSERS = {topics.MULTISINE: parse_multisine_bytes,     # lock-step, and resume files
           topics.TRAJECTORY: parse_trajectory_bytes}
#: what the controller says once its intake process has ended while it runs
ENDED = ('the command intake process ended: no trajectory command is taken from now on '
         '(restart the link controller: vts up --restart does)')


class TrajectoryIntake:
    """Takes the two command topics; hands validated commands to ``apply(command, what)``."""

    def __init__(self, node, limits, apply, respond, lockstep):
        """
        Prepare the intake of ``node``; it takes commands once :meth:`start` is called.

        ``lockstep()`` asks the graph whether it runs in lock-step now.
        """
        self.node, self.limits, self.apply, self.respond = node, limits, apply, respond
        self.lockstep = lockstep
        self.worker, self.inline, self.started = None, False, False
        # small work off the path; like the worker process, on normal scheduling
        self.chores = ThreadPoolExecutor(1, 'vts_intake_chores', initializer=normal_scheduling)
        self.done = []   # what the worker and the helpers finished, applied at the next state
        self.path_max = 0.0      # s: the longest a command kept the node's thread (window)
        self.accepted_pub = node.create_publisher(String, '~/accepted', LATCHED)
        self.echo_pub = None     # lock-step's ~/accepted_trajectory (real time: the worker's)

    def set_inline(self, inline):
        """Note whether the graph runs in lock-step; once it is known to, :meth:`start`."""
        self.inline = inline
        if inline:
            self.start()

    def start(self):
        """
        Take commands from now on: here in lock-step, else in the worker.

        Called once lock-step is known (composed, at once) or at the first state; the route
        is chosen once. In lock-step the node subscribes and parses on arrival
        (the clock waits for the controller anyway, and runs stay repeatable); in real time
        the worker process subscribes (:mod:`.intake_worker`), and nothing big ever reaches
        this process. The chores thread (normal scheduling) spawns the worker: a process
        inherits the scheduling of the thread that starts it, and a Python start-up on
        SCHED_FIFO keeps a core from every normal thread until it is done.
        """
        if self.started:
            return
        self.started = True
        self.inline = self.inline or self.lockstep()
        if self.inline:
            guard = self.node.guard
            guard.subscribe(String, topics.MULTISINE,
                            lambda data: self._finish(PARSERS[topics.MULTISINE], data), 10)
            guard.subscribe(JointTrajectory, topics.TRAJECTORY,
                            lambda data: self._finish(PARSERS[topics.TRAJECTORY], data), 10,
                            max_bytes=MAX_TRAJECTORY_BYTES)
            return
        short_gil_switch()             # the chores thread must not hold the 1 kHz path
        node = self.node
        names = {topic: node.resolve_topic_name(topic) for topic in PARSERS}
        names.update(echo=node.resolve_topic_name('~/accepted_trajectory'),
                     namespace=node.get_namespace(), node=node.get_name())
        self.worker = self.chores.submit(self._start_worker, names,
                                         node.context.get_domain_id())
        self._report_failure(self.worker)

    def _start_worker(self, names, domain_id):
        results, sending = multiprocessing.get_context('spawn').Pipe(duplex=False)
        pool = start_worker(sending, names, domain_id, self.limits)
        sending.close()                # the worker holds it now: its exit ends the reader
        threading.Thread(target=self._receive, args=(results,), name='vts_intake_results',
                         daemon=True).start()
        return pool

    def _receive(self, results):
        """Collect what the worker sends (a pipe read and an unpickle, off the path)."""
        while True:
            try:
                self.done.append(receive_pieces(results))      # list.append is atomic
            except (EOFError, OSError):      # the worker ended: said at the next state, if
                self.done.append(('failed', None, ENDED))     # the controller runs on
                return
            except Exception as error:   # noqa: B902 - said at the next state; the stream
                self.done.append(('failed', None, error))     # is out of step: stop here
                return

    def set_limits(self, limits):
        """Parse with ``limits`` from now on (here and in the worker)."""
        self.limits = limits
        if self.worker is not None:
            self._in_worker(set_limits, limits)

    def resume(self, path):
        """Take the command of a resume file (:mod:`vts_control.nodes.resume`; '': none) now."""
        if not path:
            return
        try:
            topic, data = read_resume(path)
        except ResumeError as error:
            self.respond(False, f'resume_file: {error}')
            return
        self._finish(PARSERS[topic], data)

    def _finish(self, parse, data):
        try:
            command, what = parse(data, self.limits)
        except CommandRejected as error:
            self.respond(False, str(error))
            return
        self.apply(command, what)

    def run_off_path(self, function):
        """
        Run ``function()`` on a helper thread (real time) or now (lock-step).

        Called on the 1 kHz path (the preview's points): the helper starts once the node's
        answer of the period is out (:mod:`.slack`).
        """
        if self.inline:
            function()
            return
        # woken now, the helper would take the GIL from the answer being computed
        self.node.guard.slack.defer(lambda: self._report_failure(self.chores.submit(function)))

    def _report_failure(self, future):
        # a future cancelled at the shutdown has no exception to ask for (it would raise)
        future.add_done_callback(lambda f: not f.cancelled() and f.exception() is not None
                                 and self.done.append(('failed', None, f.exception())))

    def poll(self):
        """Apply what the worker has finished (call on each state)."""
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
            kind, topic, *rest = self.done.pop(0)
            if kind == 'command':
                self.apply(*rest)
            elif kind == 'refused':
                self.respond(False, rest[0])
            elif kind == 'rejected':
                self.node.guard.reject(topic, rest[0])
            else:
                error = rest[0] if isinstance(rest[0], Exception) else RuntimeError(rest[0])
                self.node.guard.failed(f'command intake{f" of {topic}" if topic else ""}',
                                       error)

    def echo(self, command, start):
        """Publish what restores ``command`` after a restart (``~/accepted*``, latched)."""
        if isinstance(command, MultisineCommand):
            FastPath.publish(self.node, self.accepted_pub,
                             String(data=echo_document(command, start)))
        elif isinstance(command, StopCommand):
            FastPath.publish(self.node, self.accepted_pub,
                             String(data=json.dumps({'stop': True, 'ramp': 0.0})))
        elif isinstance(command, SplineCommand) and command.echo is not None:
            self._echo_trajectory(command.echo, start)

    def echo_hold(self, why):
        """
        Publish on ``~/accepted`` that no command runs now (a fault, a reset, new states).

        ``vts up`` then restarts this controller holding, not with the command it held
        before (``{"hold": why}``, :data:`HOLD`), off the 1 kHz path.
        """
        node, publisher = self.node, self.accepted_pub
        self.run_off_path(lambda: FastPath.publish(node, publisher,
                                                   String(data=json.dumps({HOLD: why}))))

    def _echo_trajectory(self, echo, start):
        """Lock-step: publish the echo here; real time: in the worker (it may hold it)."""
        if self.worker is None:
            if self.echo_pub is None:
                self.echo_pub = self.node.create_publisher(
                    JointTrajectory, '~/accepted_trajectory', LATCHED)
            self.echo_pub.publish(stamped(echo, start))
            return
        self._in_worker(publish_echo, echo, start)

    def _in_worker(self, function, *args):
        """Run ``function(*args)`` in the worker once it is up; report a failure."""
        self.worker.add_done_callback(lambda pool: pool.exception() is None and (
            self._report_failure(pool.result().submit(function, *args))))

    def close(self):
        """Stop the workers."""
        if self.worker is not None and self.worker.exception() is None:
            pool = self.worker.result()
            try:
                pool.submit(stop_worker).result(timeout=10.0)
            except Exception as error:   # noqa: B902 - a worker gone already is stopped too
                self.node.get_logger().warning(f'command intake: {error!r} at its stop')
            pool.shutdown(wait=True, cancel_futures=True)
        self.chores.shutdown(wait=True, cancel_futures=True)
