"""
The CPUs' wake-up latency held low while a real-time graph runs (Linux PM QoS).

An idle CPU sleeps in the idle state its governor picks, and a wake-up (the simulator's
period, a state arriving for a controller) first pays that state's exit. In a VM it is
worse: a halted vCPU runs again only when the host schedules it. Linux's PM QoS file
``/dev/cpu_dma_latency`` takes a bound in microseconds (a native 32-bit integer) and keeps
it while the file stays open; with 0 the idle CPUs poll instead of halting. ``cyclictest``
does the same by default. The price is power: idle cores spin while it is held. Only root
may write the file (mode 0600); elsewhere one line says so and nothing changes, as with
SCHED_FIFO (:mod:`vts_control.nodes.scheduling`).
"""

import contextlib
import errno
import struct

PATH = '/dev/cpu_dma_latency'
#: the largest bound the kernel takes (PM QoS's own default: no constraint)
MAX_US = 2_000_000_000


def check_latency(value):
    """Return '' if ``value`` (us) is a bound the kernel takes, else why not (one line)."""
    if isinstance(value, bool) or not isinstance(value, int):
        return f'CPU wake-up latency {value!r} is not a whole number of us in [0, {MAX_US}]'
    if not 0 <= value <= MAX_US:
        return f'CPU wake-up latency {value!r} us is outside [0, {MAX_US}]'
    return ''


@contextlib.contextmanager
def held_cpu_latency(microseconds, log, refuse=None, path=None):
    """
    Hold the CPUs' wake-up latency at ``microseconds`` inside the block (None: leave it).

    Yields True while held, said through ``log``. A bad value or a file this process may
    not write (``path``, None: :data:`PATH`) is told through ``refuse`` (None: ``log``) in
    one line, and the block runs without it.
    """
    if microseconds is None:
        yield False
        return
    path = PATH if path is None else path
    problem = check_latency(microseconds)
    handle = None
    if not problem:
        try:
            handle = open(path, 'wb', buffering=0)      # held open to the end
            handle.write(struct.pack('=i', microseconds))
        except OSError as error:
            if handle is not None:
                handle.close()
                handle = None
            rights = ' (root may write it)' if error.errno in (errno.EACCES, errno.EPERM) else ''
            problem = (f'CPU wake-up latency {microseconds} us not held: {path}: '
                       f'{error.strerror}{rights}')
    if problem:
        (refuse or log)(f'{problem}; idle CPUs sleep as the kernel chooses')
        yield False
        return
    log(f'CPU wake-up latency held at {microseconds} us ({path}) while the graph runs')
    try:
        yield True
    finally:
        handle.close()
