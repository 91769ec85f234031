"""
A node's ``~/status`` lines and their log, written off the 1 kHz path.

rclpy's logger finds its caller with ``inspect`` on every call, throttled or not: 0.3-0.7 ms
measured per call (the first one 20 ms), most of a control period. A controller that says
"accepted: multisine" from its state callback would answer that state a period late. So the
lines are logged without that search (:func:`log`), and the guard hands each line to this
outbox and returns; a helper thread (normal scheduling) publishes the lines on ``~/status``
in order, each once the node's answer of the period is out (:mod:`.slack`), and logs them:
every info line, warnings and errors at most once per :data:`THROTTLE_S` per kind (the
status topic has them all; the log says how many it skipped); on a composed real-time graph
their ``/rosout`` lines leave by the process's DDS outbox (:mod:`.rosout`). Diagnostics are
built and published there too (:meth:`StatusOutbox.post`).

In lock-step (:meth:`StatusOutbox.set_inline`) they go out in the caller's thread instead:
no deadline to keep, and a recorded run repeats bit for bit.
"""

import collections
import threading
import time

from rclpy.impl.implementation_singleton import rclpy_implementation
from rclpy.impl.logging_severity import LoggingSeverity
from std_msgs.msg import String
from vts_control.nodes.fast_path import FastPath
from vts_control.nodes.rosout import RosoutWriter
from vts_control.nodes.scheduling import normal_scheduling

THROTTLE_S = 1.0
SEVERITIES = {'info': LoggingSeverity.INFO, 'warn': LoggingSeverity.WARN,
              'error': LoggingSeverity.ERROR, 'trace': LoggingSeverity.ERROR}
_RCUTILS_LOG = getattr(rclpy_implementation, 'rclpy_logging_rcutils_log', None)
#: lines held at most; beyond, the oldest go (a flood of bad messages), counted
CAPACITY = 10000


def log(logger, severity, text):
    """
    Log ``text`` on rclpy's ``logger`` as its own methods do, without their caller search.

    ``logger.info`` looks its caller up with ``inspect`` on every call: 0.35-0.42 ms against
    7 us for the same line written here (measured), and a long hold of the GIL beside the
    1 kHz thread of a composed graph. The line names this function as where it came from.
    """
    if _RCUTILS_LOG is None:                    # an rclpy without it: its own way
        logger.log(text, severity)
    elif logger.is_enabled_for(severity):
        file, function, line = LOCATION
        _RCUTILS_LOG(severity, logger.name, text, function, file, line)


#: (file, function, line) that :func:`log` gives its lines
InvalidHandle = rclpy_implementation.InvalidHandle   # a destroyed node's publisher
LOCATION = (__file__, 'log', log.__code__.co_firstlineno)


class StatusOutbox:
    """Publishes and logs ``put`` lines on a thread of its own; :meth:`close` drains it."""

    def __init__(self, node, slack=None):
        """
        Create ``node``'s ``~/status`` publisher and start the thread.

        ``slack``: the node's :class:`~vts_control.nodes.slack.Slack`; the thread waits for
        it before each line or job.
        """
        self.logger, self.node, self.slack = node.get_logger(), node, slack
        self.publisher = node.create_publisher(String, '~/status', 10)
        self.rosout = RosoutWriter.of(node)     # composed real time: /rosout by the outbox
        self.lines = collections.deque()
        self.ready = threading.Condition()
        self.dropped = 0
        self.closed = self.busy = self.inline = False
        self.inline_lock = threading.Lock()
        self.last_logged = {}            # severity -> (monotonic time, lines skipped since)
        self.thread = threading.Thread(target=self._run, daemon=True,
                                       name=f'vts_status_{node.get_name()}')
        self.thread.start()

    def set_inline(self, inline):
        """Write lines in the caller's thread (lock-step) or on the outbox's own."""
        if inline and not self.inline:
            self.flush()              # what is queued first, in order
        self.inline = inline

    def put(self, severity, text, publish=True):
        """Queue ``text`` ('info', 'warn', 'error'; 'trace': logged only; 'job': run)."""
        if self.inline:
            with self.inline_lock:
                self._write(severity, text, publish)
            return
        with self.ready:
            if len(self.lines) >= CAPACITY:
                self.lines.popleft()
                self.dropped += 1
            self.lines.append((severity, text, publish))
            self.ready.notify()

    def post(self, job):
        """Run ``job()`` (a publish of its own: diagnostics) in order with the lines."""
        self.put('job', job, publish=False)

    def flush(self, timeout=5.0):
        """Wait until every queued line is out (tests, shutdown); return whether it is."""
        end = time.monotonic() + timeout
        with self.ready:
            while (self.lines or self.busy) and time.monotonic() < end:
                self.ready.wait(0.01)
            return not (self.lines or self.busy)

    def close(self):
        """Write what is queued, then stop the thread."""
        with self.ready:
            self.closed = True
            self.ready.notify()
        self.thread.join(timeout=5.0)

    def _run(self):
        normal_scheduling()
        while True:
            with self.ready:
                while not self.lines and not self.closed:
                    self.ready.wait()
                if not self.lines:
                    return
                severity, text, publish = self.lines.popleft()
                dropped = self.dropped if severity != 'job' else 0     # said with a line
                self.dropped, self.busy = self.dropped - dropped, True
            if dropped:
                text += f' ({dropped} earlier lines dropped: more than {CAPACITY} queued)'
            if self.slack is not None:
                self.slack.wait()
            try:
                with self.inline_lock:
                    if not self._write(severity, text, publish):
                        return
            finally:
                with self.ready:
                    self.busy = False
                    self.ready.notify_all()

    def _write(self, severity, text, publish):
        """Run a job, or publish and log one line; return False once the node is destroyed."""
        if severity == 'job':
            try:
                text()
            except Exception as error:   # noqa: B902 - said; the lines after it still go
                self._emit(LoggingSeverity.ERROR, f'status outbox: a job failed: {error!r}')
            return True
        try:
            if publish:
                FastPath.publish(self.node, self.publisher, String(data=text))
            self._log(severity, text)
        except InvalidHandle:       # the node is being destroyed: nothing to tell
            return False
        except Exception as error:   # noqa: B902 - the line is lost; the next ones still go
            self._emit(LoggingSeverity.ERROR, f'status outbox: a line was lost: {error!r}')
        return True

    def _log(self, severity, text):
        if severity in ('info', 'trace'):
            self._emit(SEVERITIES[severity], text)
        elif self._due(severity):
            self._emit(SEVERITIES[severity], text + self._skipped(severity))

    def _emit(self, severity, text):
        """Log one line; on a composed real-time graph write its ``/rosout`` line too."""
        log(self.logger, severity, text)
        if self.rosout is not None and self.logger.is_enabled_for(severity):
            self.rosout.write(severity, text, LOCATION)

    def _due(self, severity):
        """Tell whether a ``severity`` line may be logged now (once per THROTTLE_S)."""
        now = time.monotonic()
        last, skipped = self.last_logged.get(severity, (-THROTTLE_S, 0))
        if now - last < THROTTLE_S:
            self.last_logged[severity] = (last, skipped + 1)
            return False
        self.last_logged[severity] = (now, skipped)
        return True

    def _skipped(self, severity):
        last, skipped = self.last_logged[severity]
        self.last_logged[severity] = (last, 0)
        return f' ({skipped} more on ~/status in the last {THROTTLE_S:g} s)' if skipped else ''
