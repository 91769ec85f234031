"""
The host's own floor: a 1 kHz SCHED_FIFO loop in a process of its own, beside a benchmark.

It shares nothing with the graph (no GIL, no DDS): the lateness of its wake-ups is what the
kernel and the hypervisor alone cost a real-time thread on this machine in the same seconds
(this VM's kernel runs ``preempt=none``, so a waking thread waits for the system call running
on its core; the host steals whole milliseconds now and then). ``HostProbe`` starts it and,
once stopped, gives the longest lateness in a window of wall time, to print beside the
graph's figure for the same window. Run alone: ``python bench/host_probe.py PRIORITY OUT``
(until SIGINT or SIGTERM; OUT gets the wake-ups later than 0.2 ms as JSON). Every process
started here is ended by its PID.
"""

import json
import os
import signal
import subprocess
import sys
import tempfile
import time

PERIOD_S, RECORDED_S = 1e-3, 2e-4        # the loop's period; lateness kept above this


def run(priority, path):
    """Wake every ms on SCHED_FIFO ``priority`` until a signal; write the late wake-ups."""
    stop = []
    for sig in (signal.SIGINT, signal.SIGTERM):
        signal.signal(sig, lambda *_: stop.append(True))
    try:
        os.sched_setscheduler(0, os.SCHED_FIFO, os.sched_param(priority))
    except (PermissionError, AttributeError, OSError) as error:
        print(f'host probe: SCHED_FIFO {priority} refused ({error}); normal scheduling',
              file=sys.stderr)
    wall = time.time() - time.monotonic()
    start, step, late = time.monotonic(), 0, []
    while not stop:
        step += 1
        deadline = start + step * PERIOD_S
        remaining = deadline - time.monotonic()
        if remaining > 0:
            time.sleep(remaining)
        lateness = time.monotonic() - deadline
        if lateness > RECORDED_S:
            late.append((deadline + wall, lateness))
    with open(path, 'w') as stream:
        json.dump({'periods': step, 'late': late}, stream)


class HostProbe:
    """The probe as a child process; ``stop()``, then ``longest(begin, end)`` (ms)."""

    def __init__(self, priority=60):
        """Start the probe on SCHED_FIFO ``priority`` (above the graph's 50: the pure floor)."""
        handle, self.path = tempfile.mkstemp(prefix='vts_host_probe_', suffix='.json')
        os.close(handle)
        self.late = None
        self.child = subprocess.Popen([sys.executable, os.path.abspath(__file__),
                                       str(priority), self.path])

    def stop(self):
        """End the probe (by its PID) and read what it saw."""
        self.child.send_signal(signal.SIGTERM)
        self.child.wait(timeout=10.0)
        try:
            with open(self.path) as stream:
                self.late = json.load(stream)['late']
        finally:
            os.remove(self.path)

    def longest(self, begin, end):
        """Return the longest lateness (ms) of the wake-ups due in [begin, end) (wall, s)."""
        return 1e3 * max((lateness for due, lateness in self.late if begin <= due < end),
                         default=0.0)


if __name__ == '__main__':
    run(int(sys.argv[1]), sys.argv[2])
