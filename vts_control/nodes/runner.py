"""
The uniform ``main()`` of every node: init, spin on an EventsExecutor, clean shutdown.

Two measured quirks of rclpy 7.1's EventsExecutor shape this module: its timers only fire
while it spins with a finite timeout (``spin()`` and timeout-less waits starve them), and it
does not return on SIGINT/SIGTERM. So the runner handles both signals itself (the Python
handler completes a stop future; a 10 Hz steady heartbeat timer makes sure the handler gets
to run) and spins in slices of :data:`SLICE_S` until that future is done. The node is then
destroyed and rclpy shut down (the Jazzy idiom).

A node asked to stop stops: :func:`exit_deadline` ends the process (status 1, one line on
stderr) if it is still there ``EXIT_GRACE_S`` after the first SIGINT/SIGTERM. It watches
the signals from a thread of its own through :func:`signal.set_wakeup_fd`, so it works
while the main thread is stuck in a C call that releases the GIL (one that holds it, or a
SCHED_FIFO main thread busy on its one CPU, keeps the watcher off too), where no Python
signal handler runs (a
``hold_controller`` once spun at a full core for two hours after SIGTERM). A second signal
does not cut the grace short: a terminal's Ctrl-C and ``vts up``'s own SIGINT arrive
together.
"""

import os
import signal
import sys
import threading

import rclpy
from rclpy.clock import Clock, ClockType
from rclpy.exceptions import ParameterException
from rclpy.executors import ExternalShutdownException
from rclpy.experimental import EventsExecutor
from rclpy.signals import SignalHandlerOptions
from rclpy.task import Future
from vts_control.core.errors import VtsError
from vts_control.nodes.scheduling import freeze_heap
from vts_control.nodes.transport import (enlarge_receive_buffers, ensure_localhost_discovery,
                                         use_udp_user_data)

HEARTBEAT_S = 0.1
SLICE_S = 0.5
#: s from the first stop signal to a forced exit (a node's clean stop takes well under 1 s)
EXIT_GRACE_S = 10.0
STOP_SIGNALS = (signal.SIGINT, signal.SIGTERM)


def install_stop_signals(stop):
    """Complete ``stop`` on SIGINT or SIGTERM; return the previous handlers."""
    def handler(signum, _frame):
        if not stop.done():
            stop.set_result(signal.Signals(signum).name)
    return {sig: signal.signal(sig, handler) for sig in STOP_SIGNALS}


def exit_deadline(name, grace=EXIT_GRACE_S):
    """
    End this process ``grace`` s after its first stop signal (call from the main thread).

    Needs Python handlers for the signals (:func:`install_stop_signals`): the interpreter's
    C handler writes each signal's number to the wake-up pipe, which the watcher reads.
    """
    read_fd, write_fd = os.pipe()
    os.set_blocking(write_fd, False)
    signal.set_wakeup_fd(write_fd, warn_on_full_buffer=False)

    def watch():
        while os.read(read_fd, 1)[0] not in STOP_SIGNALS:
            pass
        threading.Event().wait(grace)       # the process is normally gone long before
        os.write(2, f'{name}: still running {grace:g} s after the stop signal: exiting '
                    f'now\n'.encode())
        os._exit(1)
    threading.Thread(target=watch, daemon=True, name='vts_exit_deadline').start()


def spin_until(executor, future, timeout=None):
    """
    Spin ``executor`` until ``future`` is done or ``timeout`` s of wall time pass.

    The executor is spun on a private wake-up future in finite slices; a wall-clock
    ``threading.Timer`` enforces the timeout (the executor's own timeout is not honoured
    while events keep arriving, e.g. a lock-step graph running flat out).
    """
    wake, lock = Future(), threading.Lock()

    def wake_up(_=None):
        with lock:
            if not wake.done():
                wake.set_result(True)
    future.add_done_callback(wake_up)
    alarm = None
    if timeout is not None:
        alarm = threading.Timer(max(timeout, 0.0), wake_up)
        alarm.daemon = True
        alarm.start()
    try:
        while not wake.done() and executor.context.ok():
            executor.spin_until_future_complete(wake, timeout_sec=SLICE_S)
    finally:
        if alarm is not None:
            alarm.cancel()
    return future.done()


def spin_until_stopped(executor, node, stop, timeout=None):
    """Spin until ``stop`` completes (signals) or ``timeout`` s pass."""
    heartbeat = node.create_timer(HEARTBEAT_S, lambda: None,
                                  clock=Clock(clock_type=ClockType.STEADY_TIME))
    try:
        spin_until(executor, stop, timeout)
    finally:
        node.destroy_timer(heartbeat)


def destroy(node):
    """Destroy ``node``, its queued status lines written out first (see ``guard``)."""
    guard = getattr(node, 'guard', None)
    if guard is not None:
        guard.close()
    node.destroy_node()


def run_node(node_class, args=None, exit_grace=EXIT_GRACE_S):
    """
    Create ``node_class()`` and spin it until SIGINT/SIGTERM or shutdown.

    A node whose parameters are refused at start exits with status 2 and one line. One that
    has not stopped ``exit_grace`` s after the signal is ended (:func:`exit_deadline`).
    """
    stop = Future()
    install_stop_signals(stop)
    exit_deadline(node_class.__name__, exit_grace)
    ensure_localhost_discovery()        # a node started by hand stays on loopback too
    use_udp_user_data()
    rclpy.init(args=args, signal_handler_options=SignalHandlerOptions.NO)
    node = None
    try:
        node = node_class()
        enlarge_receive_buffers(node.get_logger().warning)
        executor = EventsExecutor()
        executor.add_node(node)
        freeze_heap()
        spin_until_stopped(executor, node, stop)
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    except (ValueError, VtsError, ParameterException) as error:
        print(f'{node_class.__name__}: error: {error}', file=sys.stderr)
        sys.exit(2)
    finally:
        if node is not None:
            destroy(node)
        rclpy.try_shutdown()
