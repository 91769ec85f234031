"""
The slack of a period: a 1 kHz node's helper threads start their work once its answer is out.

A helper thread of a real-time node (the status lines and diagnostics of
:mod:`.status_outbox`, the preview's points of :mod:`.plan_publisher`) holds the GIL through
each C call it makes, an rclpy publish for the whole DDS write. Woken from inside the 1 kHz
callback that handed it the job, it took the GIL from the answer still being computed:
traced in a link controller on SCHED_FIFO following a 10,000-point trajectory (processes
mode, 32 s, a preview refresh every 0.5 s), 38 and 34 of the 64 answers that refreshed the
preview took over 0.8 ms (the others 0.06-0.3 ms); with this gate 5 and 0 did. So the 1 kHz
path defers the start of such a job until its answer is out (:meth:`defer`, started by
:meth:`answered`), and a helper thread woken otherwise waits for the next answer before each
job (:meth:`wait`, at most :data:`WAIT_S`: with no states flowing the job goes anyway): it
then has the rest of the period.
"""

import threading

#: the longest a helper waits for an answer to go out (s): two periods at 1 kHz
WAIT_S = 0.002


class Slack:
    """A gate the 1 kHz path opens after each answer; helpers wait for it."""

    def __init__(self):
        """Start closed, with nothing deferred."""
        self.event = threading.Event()
        self.deferred = []

    def defer(self, start):
        """On the 1 kHz path: call ``start()`` (which wakes a helper) once the answer is out."""
        self.deferred.append(start)

    def answered(self):
        """Say that this period's answer is out (the 1 kHz path); start what was deferred."""
        self.event.set()
        while self.deferred:
            self.deferred.pop(0)()

    def wait(self, timeout=WAIT_S):
        """Wait for the next answer to go out, at most ``timeout`` s (a helper thread)."""
        self.event.clear()
        self.event.wait(timeout)
