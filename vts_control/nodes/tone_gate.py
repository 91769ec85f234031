"""
Lock-step: the stiffness controller's answer to a state waits for the tone estimate due.

The lock-step clock waits for the commands, not for the estimator, so how far the estimator
lags in sim time would depend on the machine (a blend's fit costs tens of milliseconds).
In lock-step the answer to the state at t therefore waits until the estimate stamped at or
after ``t - latency`` has come (one estimator update period): the stiffness then depends on
sim time only, and runs repeat exactly. An estimator that does not answer within
:data:`WAIT_S` of wall time (stalled, gone) is not waited for until it sends again. In real
time nothing waits.
"""

import time

from rclpy.clock import Clock, ClockType
from vts_control.nodes import topics
from vts_control.nodes.messages import NANOSECONDS

WAIT_S = 0.2          # longest wall-clock wait for a due estimate


class ToneGate:
    """Holds states back (lock-step only) until their estimate has come; see the module."""

    def __init__(self, node, answer, latency):
        """``answer(msg)`` answers a state; ``latency`` s is how old the due estimate may be."""
        self.node, self.answer, self.latency = node, answer, latency
        self.clock_watch = node.guard.clock_watch
        self.newest = None            # stamp (s) of the newest estimate
        self.waiting, self.since = [], None
        node.create_timer(WAIT_S / 2, node.guard.wrap(self.flush, 'tone wait'),
                          clock=Clock(clock_type=ClockType.STEADY_TIME))

    def holds(self, stamp_ns):
        """Tell whether the state stamped ``stamp_ns`` must wait for its estimate."""
        if self.newest is None or not self.clock_watch.lockstep or not (
                self.node.count_publishers(topics.DOMINANT_TONE)):
            return False
        return self.newest < stamp_ns / NANOSECONDS - self.latency - 1e-9

    def offer(self, msg):
        """Answer the state now, or keep it until its estimate comes."""
        if not self.waiting and self.newest is None:
            self.clock_watch.refresh()
        if self.waiting or self.holds(msg.stamp_ns):
            self.waiting.append(msg)
            self.since = self.since or time.monotonic()
            return
        self.answer(msg)

    def estimate(self, stamp):
        """Take the stamp (s) of an estimate that came; answer the states it was due for."""
        self.newest = stamp if self.newest is None else max(self.newest, stamp)
        while self.waiting and not self.holds(self.waiting[0].stamp_ns):
            self.answer(self.waiting.pop(0))
        if not self.waiting:
            self.since = None

    def flush(self):
        """Answer the waiting states if their estimate is more than :data:`WAIT_S` late."""
        if self.waiting and time.monotonic() - self.since > WAIT_S:
            self.node.guard.report(f'no tone estimate within {WAIT_S:g} s (wall): answering '
                                   f'{len(self.waiting)} states with the last target')
            self.newest = None             # not waited for until it sends again
            while self.waiting:
                self.answer(self.waiting.pop(0))
            self.since = None
