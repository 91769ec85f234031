"""
Multi-process bring-up: one process per node, as ``ros2 run`` would start them.

This process supervises: it starts each node's executable with the parameter file and the
bring-up's parameters, waits (with its own small monitor node) until every edge of the graph
is matched, then calls ``/vts_sim_node/start``. It reports a node that exits, restarts it
when asked to, forwards SIGINT/SIGTERM to the children (by PID) and waits for them.
"""

import os
import signal
import subprocess
import sys
import time

import rclpy
from rclpy.experimental import EventsExecutor
from rclpy.signals import SignalHandlerOptions
from rclpy.task import Future
from std_srvs.srv import Trigger
from vts_control.bringup.graph import node_parameters, NODES, unmatched_edges
from vts_control.nodes.runner import install_stop_signals, spin_until

STOP_GRACE_S = 5.0


def _param_args(values):
    args = []
    for name, value in values.items():
        if isinstance(value, bool):
            text = str(value).lower()
        elif isinstance(value, list):
            text = '[' + ','.join(f"'{v}'" for v in value) + ']'
        else:
            text = str(value)
        args += ['-p', f'{name}:={text}']
    return args


def node_command(spec, lockstep, params_file=None):
    """Return the argv that starts one node (its module's ``main``, like its console script)."""
    command = [sys.executable, '-m', spec.module, '--ros-args', '-r', f'__node:={spec.name}']
    if params_file:
        command += ['--params-file', params_file]
    return command + _param_args(node_parameters(spec, lockstep))


class Supervisor:
    """Start, watch and stop the node processes."""

    def __init__(self, lockstep=True, params_file=None, restart=0, log=print):
        """Remember how to start the nodes; nothing runs before :meth:`start`."""
        self.lockstep, self.params_file, self.restart_budget = lockstep, params_file, restart
        self.log = log
        self.children = {}
        self.restarts = dict.fromkeys((s.name for s in NODES), 0)
        self.stopping = False

    def start(self):
        """Start one process per node."""
        for spec in NODES:
            self._spawn(spec)

    def _spawn(self, spec):
        process = subprocess.Popen(node_command(spec, self.lockstep, self.params_file),
                                   env={**os.environ})
        self.children[spec.name] = (spec, process)
        self.log(f'started {spec.name} (pid {process.pid})')

    def check_children(self):
        """Report nodes that exited; restart them within the budget. Return the dead ones."""
        dead = []
        for name, (spec, process) in list(self.children.items()):
            code = process.poll()
            if code is None or self.stopping:
                continue
            self.log(f'node {name} (pid {process.pid}) exited with status {code}')
            if self.restarts[name] < self.restart_budget:
                self.restarts[name] += 1
                self.log(f'restarting {name} ({self.restarts[name]}/{self.restart_budget})')
                self._spawn(spec)
            else:
                del self.children[name]
                dead.append(name)
        return dead

    def stop(self):
        """SIGINT every child by PID, wait, then SIGTERM / SIGKILL what is left."""
        self.stopping = True
        for sig, grace in ((signal.SIGINT, STOP_GRACE_S), (signal.SIGTERM, 2.0),
                           (signal.SIGKILL, 2.0)):
            alive = [p for _, p in self.children.values() if p.poll() is None]
            if not alive:
                break
            for process in alive:
                process.send_signal(sig)
            deadline = time.monotonic() + grace
            for process in alive:
                try:
                    process.wait(timeout=max(0.0, deadline - time.monotonic()))
                except subprocess.TimeoutExpired:
                    pass
        return {name: p.returncode for name, (_, p) in self.children.items()}


def run_processes(lockstep=True, params_file=None, restart=0, duration=None, connect_timeout=30.0,
                  log=print):
    """Bring the graph up in processes, start the clock, supervise until a signal; return 0/1."""
    supervisor = Supervisor(lockstep, params_file, restart, log)
    stop = Future()
    handlers = install_stop_signals(stop)
    context = rclpy.Context()
    rclpy.init(context=context, signal_handler_options=SignalHandlerOptions.NO)
    monitor = rclpy.create_node('vts_up_monitor', context=context)
    executor = EventsExecutor(context=context)
    executor.add_node(monitor)
    status = 0
    try:
        supervisor.start()
        connected = Future()
        started = time.monotonic()

        def watch():
            if supervisor.check_children() and not stop.done():
                stop.set_result('node died')
            if not connected.done() and not unmatched_edges(monitor):
                connected.set_result(True)
        monitor.create_timer(0.05, watch)
        spin_until(executor, connected, connect_timeout)
        if not connected.done():
            missing = ', '.join(e.topic for e in unmatched_edges(monitor))
            log(f'error: graph not connected after {connect_timeout:g} s: {missing}')
            return 1
        log(f'graph connected in {time.monotonic() - started:.1f} s')
        client = monitor.create_client(Trigger, '/vts_sim_node/start')
        if not client.wait_for_service(timeout_sec=10.0):
            log('error: /vts_sim_node/start is not available')
            return 1
        reply = client.call_async(Trigger.Request())
        spin_until(executor, reply, 10.0)
        log(f'clock started: {reply.result().message if reply.done() else "no reply"}')
        spin_until(executor, stop, duration)
        if stop.done() and stop.result() == 'node died':
            status = 1
    finally:
        codes = supervisor.stop()
        log('stopped: ' + ', '.join(f'{n} ({c})' for n, c in codes.items()))
        executor.shutdown(timeout_sec=2.0)
        monitor.destroy_node()
        context.try_shutdown()
        for sig, handler in handlers.items():
            signal.signal(sig, handler)
    return status
