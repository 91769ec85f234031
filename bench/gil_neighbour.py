"""
What a helper thread costs a 1 kHz thread of the same process (composed mode's bound).

A 1 kHz loop on SCHED_FIFO 50 where the OS grants it (``intake_costs.Loop``: wake, about
0.1 ms of Python) records how late each period starts, while one neighbour thread of normal
scheduling in the same process runs, for ``SECONDS``, one kind of work in a loop: none
(it sleeps), plain Python, rclpy graph queries, rclpy's logger, or logging the way the
status outbox does (:func:`vts_control.nodes.status_outbox.log`). GIL switch interval
0.1 ms, as in the nodes. Printed per case: the loop's largest lateness and its 99.9th
percentile, and the neighbour's wall time per call.

Run: ``python bench/gil_neighbour.py`` (about 20 s; nothing else running).
"""

import os
import sys
import threading
import time

sys.path.insert(0, os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
from intake_costs import Loop  # noqa: E402
import numpy as np  # noqa: E402
import rclpy  # noqa: E402
from rclpy.impl.logging_severity import LoggingSeverity  # noqa: E402
from vts_control.nodes.status_outbox import log  # noqa: E402
from vts_control.nodes.transport import ensure_localhost_discovery  # noqa: E402

ensure_localhost_discovery()

SECONDS = 3.0


def neighbours(node):
    """Return {case: one call of the neighbour's work}."""
    logger = node.get_logger()
    return {
        'none (sleeps 1 ms)': lambda: time.sleep(1e-3),
        'plain Python': lambda: sum(range(1000)),
        'rclpy graph query': lambda: node.get_publishers_info_by_topic('/chatter'),
        'rclpy logger.info': lambda: logger.info('a status line'),
        'status outbox log': lambda: log(logger, LoggingSeverity.INFO, 'a status line'),
    }


def run_beside(loop, work):
    """Run ``work`` in a loop for SECONDS; return (the loop's latenesses, wall s per call)."""
    calls, began = 0, time.monotonic()
    while time.monotonic() - began < SECONDS:
        work()
        calls += 1
    ended = time.monotonic()
    lateness = [late for at, late in loop.records if began <= at < ended]
    return np.array(lateness), (ended - began) / max(calls, 1)


def main():
    """Print the table of the module docstring."""
    sys.setswitchinterval(1e-4)
    rclpy.init()
    node = rclpy.create_node('gil_neighbour')
    loop = Loop()
    devnull, stderr = os.open(os.devnull, os.O_WRONLY), os.dup(2)
    time.sleep(0.5)
    print(f'1 kHz loop on {"SCHED_FIFO 50" if loop.granted else "normal scheduling"}; '
          'the neighbour on normal scheduling', flush=True)
    for name, work in neighbours(node).items():
        result = []
        helper = threading.Thread(target=lambda: result.append(run_beside(loop, work)))
        os.dup2(devnull, 2)                # the loggers' lines
        try:
            helper.start()
            helper.join()
        finally:
            os.dup2(stderr, 2)
        lateness, per_call = result[0]
        print(f'  {name:<20} loop late at most {1e3 * lateness.max():6.3f} ms, p99.9 '
              f'{1e3 * np.quantile(lateness, 0.999):.3f} ms; neighbour '
              f'{1e6 * per_call:8.1f} us of wall time per call', flush=True)
    loop.stop = True
    node.destroy_node()
    rclpy.shutdown()


if __name__ == '__main__':
    main()
