"""
The ROS domains of the benchmarks: apart from the tests' (1-200, ``test/ros_harness.py``).

A benchmark's graph and a test's on one domain hear each other. On 2026-12-22 a 10-minute
real-time soak of ``bench_realtime.py`` on domain 150-189 ran beside lock-step tests drawing
from 1-200: it had 58 watchdog trips and 121,530 states missing from its bag, and its live
energy meter read 47,570 J per oscillation, about what one ground-truth message stamped near
0 s (a lock-step sim's) followed by one stamped in wall time gives. ROS 2 on Linux keeps
215-232 clear of the ephemeral ports, so the benchmarks draw from there.
"""

import os

FIRST, LAST = 215, 232
TESTS = range(1, 201)       # next_domain_id() of test/ros_harness.py


def bench_domain(offset, span):
    """Return a domain in ``FIRST + offset`` .. ``+ span - 1``, varied with this process's PID."""
    if offset < 0 or span < 1 or FIRST + offset + span - 1 > LAST:
        raise ValueError(f'benchmark domains {FIRST + offset}..{FIRST + offset + span - 1} '
                         f'leave {FIRST}..{LAST}')
    return FIRST + offset + os.getpid() % span
