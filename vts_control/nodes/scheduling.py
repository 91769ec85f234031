"""
Real-time scheduling where the OS grants it (SCHED_FIFO), normal scheduling where it does not.

ros2_control's controller manager does the same: it asks for SCHED_FIFO and, if the user has
no rtprio rights (``ulimit -r``, ``/etc/security/limits.conf``), says so once and carries on.
"""

import os
import threading

MAX_PRIORITY = 99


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


def fifo_preexec(priority):
    """Return a ``preexec_fn`` that puts a child process (all its threads) on SCHED_FIFO."""
    def preexec():
        os.sched_setscheduler(0, os.SCHED_FIFO, os.sched_param(priority))
    return preexec
