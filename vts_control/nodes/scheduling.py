"""
Real-time scheduling where the OS grants it (SCHED_FIFO), normal scheduling where it does not.

ros2_control's controller manager does the same: it asks for SCHED_FIFO and, if the user has
no rtprio rights (``ulimit -r``, ``/etc/security/limits.conf``), says so once and carries on.
"""

import gc
import os
import sys
import threading

MAX_PRIORITY = 99
#: GIL switch interval (s) of a process whose 1 kHz path shares it with other threads
SWITCH_INTERVAL_S = 1e-4


def short_gil_switch():
    """
    Make a thread that holds the GIL hand it over within :data:`SWITCH_INTERVAL_S`.

    Python's default is 5 ms: a helper thread running Python code (a plan of a few hundred
    points, a callback of another node) would then hold the 1 kHz path up to 5 periods.
    """
    sys.setswitchinterval(SWITCH_INTERVAL_S)


def freeze_heap():
    """
    Keep the cyclic garbage collector's passes short: put what is alive now out of its reach.

    Call it once a node (or a composed graph) is built, before it spins. A full pass of the
    collector walks every tracked object and holds the GIL meanwhile: 17-106 ms in the node
    processes (36,000-200,000 objects: modules, functions, a received trajectory), taken on
    whichever thread allocated last, the 1 kHz one included (measured with ``gc.callbacks``).
    After :func:`gc.freeze` it walks only the objects made since.
    """
    gc.collect()
    gc.freeze()


def check_priority(priority):
    """Return '' if ``priority`` is a valid SCHED_FIFO priority (0 = off), else why not."""
    if isinstance(priority, bool) or not isinstance(priority, int) or not (
            0 <= priority <= MAX_PRIORITY):
        return (f'real-time priority {priority!r} is outside the allowed range [0, '
                f'{MAX_PRIORITY}] (0: normal scheduling)')
    return ''


def apply_priority(priority, log, what='this thread'):
    """
    Put the calling thread on SCHED_FIFO at ``priority`` (0: leave it alone).

    Returns True when granted. Refusal (no rights, or the OS lacks SCHED_FIFO) is reported
    through ``log`` in one line and the thread keeps normal scheduling.
    """
    problem = check_priority(priority)
    if problem:
        log(f'{problem}; {what} runs with normal scheduling')
        return False
    if priority == 0:
        return False
    if not hasattr(os, 'sched_setscheduler'):
        log(f'SCHED_FIFO is not available on this OS; {what} runs with normal scheduling')
        return False
    try:
        os.sched_setscheduler(threading.get_native_id(), os.SCHED_FIFO,
                              os.sched_param(priority))
    except PermissionError:
        log(f'SCHED_FIFO priority {priority} is not permitted (needs CAP_SYS_NICE or an '
            f'rtprio limit, see the README); {what} runs with normal scheduling')
        return False
    except OSError as error:
        log(f'SCHED_FIFO priority {priority} refused ({error.strerror}); {what} runs with '
            f'normal scheduling')
        return False
    return True


def probe_priority(priority):
    """
    Return '' if this process may use SCHED_FIFO at ``priority``, else the reason (one line).

    The calling thread tries it and goes back to normal scheduling at once.
    """
    problem = check_priority(priority)
    if problem or priority == 0:
        return problem
    if not hasattr(os, 'sched_setscheduler'):
        return 'SCHED_FIFO is not available on this OS'
    tid = threading.get_native_id()
    try:
        os.sched_setscheduler(tid, os.SCHED_FIFO, os.sched_param(priority))
    except PermissionError:
        return (f'SCHED_FIFO priority {priority} is not permitted (needs CAP_SYS_NICE or an '
                f'rtprio limit, see the README)')
    except OSError as error:
        return f'SCHED_FIFO priority {priority} refused ({error.strerror})'
    os.sched_setscheduler(tid, os.SCHED_OTHER, os.sched_param(0))
    return ''


def normal_scheduling():
    """
    Put the calling thread (and the threads it starts) back on normal scheduling, any CPU.

    For helper threads, worker processes and children (as a ``preexec_fn``: in a forked
    child the one thread is the process) of a node on SCHED_FIFO, which inherit it: at
    the same priority FIFO does not time-slice, so a helper parsing a long trajectory would
    keep the 1 kHz path off its core until it is done. A helper of a node that ``vts up
    --rt-cpu`` pinned to one CPU may run on every CPU again. A no-op where nothing is real
    time or pinned.
    """
    tid = threading.get_native_id()
    if hasattr(os, 'sched_getscheduler') and os.sched_getscheduler(0) != os.SCHED_OTHER:
        os.sched_setscheduler(tid, os.SCHED_OTHER, os.sched_param(0))
    if hasattr(os, 'sched_setaffinity'):
        try:        # the kernel keeps the CPUs of the process's cpuset among these
            os.sched_setaffinity(tid, range(os.cpu_count() or 1))
        except OSError:
            pass


def cpu_list(cpus):
    """Return a set of CPUs as the kernel writes one: ``0-3,6``."""
    runs, ordered = [], sorted(cpus)
    for cpu in ordered:
        if runs and cpu == runs[-1][1] + 1:
            runs[-1][1] = cpu
        else:
            runs.append([cpu, cpu])
    return ','.join(str(a) if a == b else f'{a}-{b}' for a, b in runs)


def check_cpu(cpu, allowed):
    """Return '' if ``cpu`` is one of the CPUs ``allowed`` (a set), else why not (one line)."""
    if isinstance(cpu, bool) or not isinstance(cpu, int) or cpu not in allowed:
        return f'CPU {cpu!r} is not one this process may run on ({cpu_list(allowed)})'
    return ''


def child_preexec(priority=0, cpus=None):
    """
    Return a ``preexec_fn`` that places a child process (all its threads).

    ``priority``: SCHED_FIFO at it (0: normal scheduling); ``cpus``: the set of CPUs it may
    run on (None: every CPU this process may).
    """
    def preexec():
        if priority:
            os.sched_setscheduler(0, os.SCHED_FIFO, os.sched_param(priority))
        if cpus:
            os.sched_setaffinity(0, cpus)
    return preexec
