"""
The real-time clock of the simulator node: a driver's tick on its own thread.

A hardware driver samples its encoders on its own clock, publishes every state and, at each
tick, applies the newest command it holds. This thread does the same on the steady clock:
at tick k it latches the newest commands, integrates the period that just ended, samples
the encoders and publishes state k stamped with its nominal sample time. A tick that starts
a whole period late or more (its state goes out after the next period began) is a deadline
miss; the states of missed periods are still integrated and published (stamps stay on the
period grid). The lateness of every tick goes into a histogram (p50, p99). The thread may
run on SCHED_FIFO (``realtime.priority``); the node's executor only takes the commands.
The period grid starts when state 0 is out: on a composed graph's fast path its publication
runs the controllers' first answer, whose code runs for the first time (up to 4.4 ms,
measured), and the first dozen ticks were late by a period or more, catching up. The stamps
stay on their grid from state 0's; they trail the steady clock by that first answer.

The clock also measures the loop as the driver sees it (:class:`LoopStats`): command
latency from the publication of a state to the arrival of its answer, and whether that
answer was in hand at the next tick (applied one period after its sample, the normal case).
"""

import bisect
import contextlib
import math
import threading
import time

from vts_control.nodes.cpu_latency import held_cpu_latency
from vts_control.nodes.scheduling import apply_priority, short_gil_switch

#: latency histogram bins (s): 10 us .. 10 s, 20 per decade
BINS = [10 ** (-5 + i / 20.0) for i in range(121)]


class Histogram:
    """Counts of durations (s) in the log-spaced :data:`BINS`; percentiles of them all."""

    def __init__(self):
        """Start empty."""
        self.counts = [0] * (len(BINS) + 1)

    def add(self, seconds):
        """Count one duration."""
        self.counts[bisect.bisect_left(BINS, seconds)] += 1

    def percentiles(self, shares=(0.5, 0.99)):
        """Return the durations (s) below which ``shares`` of the counts lie (NaN: none)."""
        total, out = sum(self.counts), []
        for share in shares:
            count = 0
            for i, n in enumerate(self.counts):
                count += n
                if total and count >= share * total:
                    out.append(BINS[min(i, len(BINS) - 1)])
                    break
            else:
                out.append(math.nan)
        return tuple(out)


class LoopStats:
    """Counters and latency histograms of the real-time loop (thread-safe enough: GIL)."""

    def __init__(self):
        """Start empty."""
        self.histogram = Histogram()         # command latency
        self.lateness = Histogram()          # tick start after its deadline
        self.window = []
        self.max_latency = 0.0
        self.periods = self.misses = self.answered = self.late = 0
        self.reported_periods = 0       # periods counted by the last diagnostics

    def latency(self, seconds):
        """Record one command latency."""
        self.histogram.add(seconds)
        self.window.append(seconds)
        self.max_latency = max(self.max_latency, seconds)

    def percentiles(self, values=None):
        """Return (p50, p99) in s of ``values`` or of the whole histogram (NaN if empty)."""
        if values is not None:
            ordered = sorted(values)
            if not ordered:
                return math.nan, math.nan
            return (ordered[len(ordered) // 2],
                    ordered[min(len(ordered) - 1, int(0.99 * len(ordered)))])
        return self.histogram.percentiles()

    def take_window(self):
        """Return and clear the latencies recorded since the last call."""
        window, self.window = self.window, []
        return window


class RealtimeClock:
    """Steps ``node.step_once()`` at the control period on a thread of its own."""

    def __init__(self, node, period_ns, priority, cpu_latency=-1):
        """
        Prepare the thread; nothing runs before :meth:`start`.

        ``cpu_latency``: the CPUs' wake-up latency (us) held while it runs (-1: not held).
        """
        self.node, self.period_ns, self.priority = node, period_ns, priority
        self.cpu_latency = None if cpu_latency < 0 else cpu_latency
        self.latency_hold = contextlib.ExitStack()        # closed by :meth:`stop`
        self.stats = LoopStats()
        self.lock = threading.RLock()
        self.stop_event = threading.Event()
        self.thread = threading.Thread(target=self._run, name='vts_sim_realtime', daemon=True)
        self.start_mono = self.start_stamp = 0
        self.published_at = {}           # step -> monotonic ns of its publication
        self.max_lateness = 0.0

    def start(self):
        """Start ticking now; state 0 is published at once."""
        # the executor thread takes the commands; whoever holds the GIL gives it up within
        # this, so a tick never waits the 5 ms default behind a callback
        short_gil_switch()
        logger = self.node.get_logger()
        self.latency_hold.enter_context(held_cpu_latency(self.cpu_latency, logger.info,
                                                         logger.warn))
        self.start_stamp = self.node.get_clock().now().nanoseconds
        self.start_mono = time.monotonic_ns()
        self.thread.start()

    def stop(self):
        """Stop the thread and wait for it."""
        self.stop_event.set()
        if self.thread.is_alive():
            self.thread.join(timeout=2.0)
        self.latency_hold.close()

    def stamp_ns(self, step):
        """Return the nominal sample time (ROS time, ns) of ``step``."""
        return self.start_stamp + step * self.period_ns

    def _run(self):
        apply_priority(self.priority, self.node.get_logger().warn, 'the sim tick thread')
        node, period = self.node, self.period_ns
        # an exception is said on ~/status and the thread lives on; it waits a period first
        # (a step that did not advance would be due again at once: a SCHED_FIFO busy loop)
        tick = node.guard.wrap(self._tick, 'the tick', locked=False)
        node.guard.wrap(node.publish_state, 'the first state', locked=False)()
        self.published_at[0] = self.start_mono = time.monotonic_ns()
        while not self.stop_event.is_set():
            step = node.actuator.step + 1
            deadline = self.start_mono + step * period
            remaining = deadline - time.monotonic_ns()
            if remaining > 0 and self.stop_event.wait(remaining * 1e-9):
                return
            lateness = (time.monotonic_ns() - deadline) * 1e-9
            self.max_lateness = max(self.max_lateness, lateness)
            if not tick(step, lateness) and self.stop_event.wait(period * 1e-9):
                return

    def _tick(self, step, lateness):
        """Integrate the period that ended (under the lock), publish its state; return True."""
        node, stats = self.node, self.stats
        with self.lock:            # the command callbacks write the schedule
            stats.periods += 1
            stats.misses += lateness >= self.period_ns * 1e-9
            stats.lateness.add(lateness)
            # was the answer to the previous state in hand at this tick?
            if node.answered_stamp('drive') == self.stamp_ns(step - 1):
                stats.answered += 1
            else:
                stats.late += 1
            node.actuator.advance()
        # outside the lock: on a fast path this call runs the controllers, whose commands
        # come back into the command callbacks
        self.published_at[step] = time.monotonic_ns()
        self.published_at.pop(step - 1000, None)
        node.publish_state()
        return True

    def on_command(self, stamp_ns):
        """Record the latency of a command answering the state stamped ``stamp_ns``."""
        step, rest = divmod(stamp_ns - self.start_stamp, self.period_ns)
        sent = self.published_at.get(step) if rest == 0 else None
        if sent is not None:
            self.stats.latency((time.monotonic_ns() - sent) * 1e-9)
