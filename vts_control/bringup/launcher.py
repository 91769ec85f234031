"""
``vts up`` without launch: bring the graph up, start the clocks, watch it, stop it.

Both modes wait until every publisher -> subscriber edge of every actuator is matched, then
start the simulators (the lock-step clock master last). In real time a live health line is
printed (:mod:`vts_control.bringup.health`) and ``--duration`` ends with a summary. With
``--rt-priority N`` the 1 kHz path runs on SCHED_FIFO where the OS grants it (processes: the
simulator at N and the controllers at N - 1, every thread of those processes; composed: the
whole process, the side executor back on normal scheduling); where it does not, one line
says so and everything runs on normal scheduling. ``--rt-cpu C`` (processes) places the
nodes on CPUs (by default, on SCHED_FIFO, the last one: :mod:`vts_control.bringup.placement`).
"""

from dataclasses import dataclass, field
import os
import signal
import time
from typing import Dict, Optional, Tuple, Union

import rclpy
from rclpy.experimental import EventsExecutor
from rclpy.signals import SignalHandlerOptions
from rclpy.task import Future
from std_srvs.srv import Trigger
from vts_control.bringup.graph import unmatched_edges
from vts_control.bringup.health import HealthMonitor
from vts_control.bringup.placement import AUTO, crowding, node_placement
from vts_control.bringup.restore import RestartRestorer
from vts_control.nodes import topics
from vts_control.nodes.runner import install_stop_signals, spin_until
from vts_control.nodes.scheduling import probe_priority
from vts_control.nodes.transport import enlarge_receive_buffers


@dataclass
class UpOptions:
    """What ``vts up`` was asked for."""

    processes: bool = False
    lockstep: bool = False
    namespaces: Tuple[str, ...] = (topics.DEFAULT_NAMESPACE,)
    params_file: Optional[str] = None
    actuator_params: Dict[str, str] = field(default_factory=dict)
    restart: int = 0
    duration: Optional[float] = None
    rt_priority: int = 0
    rt_cpu: Union[int, str] = AUTO       # a CPU, 'auto' or 'off'
    health_every: float = 2.0


def granted_priority(options, log):
    """Return the SCHED_FIFO priority to use (0 after a one-line refusal)."""
    if not options.rt_priority:
        return 0
    problem = probe_priority(options.rt_priority)
    if problem:
        log(f'{problem}; the graph runs with normal scheduling')
        return 0
    return options.rt_priority


def _warn_if_crowded(options, log):
    line = crowding(options, len(os.sched_getaffinity(0)))
    if line:
        log(line)


def _monitor(log):
    context = rclpy.Context()
    rclpy.init(context=context, signal_handler_options=SignalHandlerOptions.NO)
    node = rclpy.create_node('vts_up_monitor', context=context)
    enlarge_receive_buffers(log)             # the restore echoes come in bursts
    executor = EventsExecutor(context=context)
    executor.add_node(node)
    return context, node, executor


def start_simulators(node, executor, namespaces, log, timeout=10.0):
    """Call ``<ns>/vts_sim_node/start`` for every actuator, the lock-step clock master last."""
    for namespace in reversed(namespaces):
        name = topics.private(namespace, 'vts_sim_node', 'start')
        client = node.create_client(Trigger, name)
        if not client.wait_for_service(timeout_sec=timeout):
            log(f'error: {name} is not available')
            return False
        reply = client.call_async(Trigger.Request())
        spin_until(executor, reply, timeout)
        if not reply.done():
            log(f'error: {name} did not answer within {timeout:g} s: the clock is not started')
            return False
        log(f'clock started ({namespace}): {reply.result().message}')
    return True


def run_processes(options, log=print):
    """Bring the graph up in processes, supervise until a signal; return 0/1."""
    from vts_control.bringup.processes import Supervisor
    _warn_if_crowded(options, log)
    priority = granted_priority(options, log)
    supervisor = Supervisor(options.lockstep, options.params_file, options.restart, log,
                            options.namespaces, options.actuator_params)
    supervisor.preexec = node_placement(options, priority, log)
    stop = Future()
    handlers = install_stop_signals(stop)
    context, monitor, executor = _monitor(log)
    health = HealthMonitor(monitor, options.namespaces, log,
                           0 if options.lockstep else options.health_every)
    restorer = RestartRestorer(monitor, options.namespaces, log)
    status = 0
    try:
        supervisor.start()
        connected, started = Future(), time.monotonic()

        def missing():
            return unmatched_edges(monitor, options.namespaces, lockstep=options.lockstep)

        def watch():
            if stop.done():             # stopping: a child that ends now is not restarted
                return
            if supervisor.check_children(restorer.remembered, restorer.restarting):
                stop.set_result('node died')
            if not connected.done() and not missing():
                connected.set_result(True)
            if connected.done() and supervisor.restarted and not missing():
                supervisor.restarted = [n for n in supervisor.restarted
                                        if not restorer.restore(n)]
                if not supervisor.restarted:
                    log('graph whole again: every edge is matched after the restart')
        monitor.create_timer(0.05, watch)
        # a signal during the bring-up ends the wait (a terminal's Ctrl-C reaches the
        # children too: they end, and are not restarted)
        stop.add_done_callback(lambda _: connected.done() or connected.set_result(False))
        spin_until(executor, connected, 30.0)
        if stop.done():
            log(f'stopped before the graph was up ({stop.result()})')
            return 1 if stop.result() == 'node died' else 0
        if not connected.done():
            log(f'error: graph not connected after 30 s: {", ".join(missing())}')
            return 1
        log(f'graph connected in {time.monotonic() - started:.1f} s')
        if not start_simulators(monitor, executor, options.namespaces, log):
            return 1
        spin_until(executor, stop, options.duration)
        if stop.done() and stop.result() == 'node died':
            status = 1
        elif not options.lockstep:
            health.summary()
    finally:
        codes = supervisor.stop()
        restorer.close()
        log('stopped: ' + ', '.join(f'{n} ({c})' for n, c in codes.items()))
        executor.shutdown(timeout_sec=2.0)
        monitor.destroy_node()
        context.try_shutdown()
        for sig, handler in handlers.items():
            signal.signal(sig, handler)
    return status


def run_composed(options, log=print):
    """Bring the graph up in this process, run until a signal (or the duration); return 0/1."""
    from vts_control.bringup.composed import ComposedGraph
    _warn_if_crowded(options, log)
    priority = granted_priority(options, log)
    if isinstance(options.rt_cpu, int):
        log('--rt-cpu places the node processes of --processes; the composed graph runs on '
            'every CPU (its 1 kHz path is one thread)')
    if priority:
        os.sched_setscheduler(0, os.SCHED_FIFO, os.sched_param(priority))
    graph = ComposedGraph(options.lockstep, options.params_file,
                          namespaces=options.namespaces, actuator_params=options.actuator_params)
    try:
        watcher = rclpy.create_node('vts_up_monitor', context=graph.context)
        graph.add_side_node(watcher)
        health = HealthMonitor(watcher, graph.namespaces, log,
                               0 if options.lockstep else options.health_every)
        missing = graph.connect()
        if missing:
            log(f'error: graph not connected: {", ".join(missing)}')
            return 1
        graph.start_clock()
        log('graph connected (composed); clock started')
        graph.run(options.duration)
        if not options.lockstep:
            health.summary()
    finally:
        graph.close()
    log('stopped')
    return 0
