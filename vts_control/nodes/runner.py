"""
The uniform ``main()`` of every node: init, spin on an EventsExecutor, clean shutdown.

Two measured quirks of rclpy 7.1's EventsExecutor shape this module: its timers only fire
while it spins with a finite timeout (``spin()`` and timeout-less waits starve them), and it
does not return on SIGINT/SIGTERM. So the runner handles both signals itself (the Python
handler completes a stop future; a 10 Hz steady heartbeat timer makes sure the handler gets
to run) and spins in slices of :data:`SLICE_S` until that future is done. The node is then
destroyed and rclpy shut down (the Jazzy idiom).
"""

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
from vts_control.nodes.transport import enlarge_receive_buffers, use_udp_user_data

HEARTBEAT_S = 0.1
SLICE_S = 0.5


def install_stop_signals(stop):
    """Complete ``stop`` on SIGINT or SIGTERM; return the previous handlers."""
    def handler(signum, _frame):
        if not stop.done():
            stop.set_result(signal.Signals(signum).name)
    return {sig: signal.signal(sig, handler) for sig in (signal.SIGINT, signal.SIGTERM)}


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


def run_node(node_class, args=None):
    """
    Create ``node_class()`` and spin it until SIGINT/SIGTERM or shutdown.

    A node whose parameters are refused at start exits with status 2 and one line.
    """
    stop = Future()
    install_stop_signals(stop)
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
