"""
Composed bring-up: every node of every actuator in this process (a component container).

Each actuator's node set lives in its namespace (``/vts`` by default). In lock-step the first
actuator's simulator is the clock master of all of them. The executors: in lock-step one
EventsExecutor runs everything (the clock waits for the slowest node anyway). In real time
the 1 kHz path runs on the simulator's tick thread: the states, drive and bearing commands
go straight between the nodes of the process (:mod:`vts_control.nodes.fast_path`), the
controllers' other callbacks run on the main executor, and anything added later
(:meth:`ComposedGraph.add_side_node`) on a side executor. The tone estimator runs in a
process of its own in real time: its fits hold the GIL in long numpy calls (a blend's, tens
of milliseconds), and a fitting thread beside the tick thread made 48 % of the ticks late
(measured), which no thread priority in one Python process can prevent.
"""

import os
import signal
import subprocess
import threading

import rclpy
from rclpy.executors import ExternalShutdownException
from rclpy.experimental import EventsExecutor
from rclpy.parameter import Parameter
from rclpy.signals import SignalHandlerOptions
from rclpy.task import Future
from vts_control.bringup.graph import EDGES, node_parameters, NODES, unmatched_edges
from vts_control.core.errors import RefusedParameterError, VtsError
from vts_control.nodes import topics
from vts_control.nodes.fast_path import FastPath
from vts_control.nodes.runner import (destroy, install_stop_signals, spin_until,
                                      spin_until_stopped)
from vts_control.nodes.scheduling import freeze_heap, normal_scheduling, short_gil_switch
from vts_control.nodes.transport import enlarge_receive_buffers

#: nodes on the 1 kHz path (real time: their own executor thread)
FAST_PATH = ('vts_sim_node', 'link_controller', 'stiffness_controller')
#: nodes that run in a process of their own in real time (their computations hold the GIL)
OWN_PROCESS = ('tone_estimator',)
#: topics the simulator's tick thread carries to them directly (real time, :mod:`fast_path`)
FAST_TOPICS = (topics.JOINT_STATES, topics.DRIVE_COMMAND, topics.BEARING_COMMAND)


def params_arguments(params_files):
    """Return ``--ros-args --params-file F ...`` for a list of files (empty list: none)."""
    files = [f for f in params_files or () if f]
    return ['--ros-args'] + [a for f in files for a in ('--params-file', f)] if files else []


class ComposedGraph:
    """Create the node sets in one context; ``connect()`` then ``run()``."""

    def __init__(self, lockstep=True, params_file=None, overrides=None, context=None,
                 specs=NODES, edges=EDGES, namespaces=(topics.DEFAULT_NAMESPACE,),
                 actuator_params=None):
        """
        Create each node of ``specs`` for each namespace, with the bring-up's parameters.

        ``overrides``: {node name or fully qualified name: {parameter: value}};
        ``actuator_params``: {namespace: parameter file} for one actuator's nodes only.
        The side executor's thread and the children run on normal scheduling, whatever the
        process runs on (``vts up --rt-priority``: SCHED_FIFO).
        """
        self.context = context or rclpy.Context()
        self.lockstep, self.edges = lockstep, edges
        self.namespaces = tuple(topics.normalize_namespace(n) for n in namespaces)
        if not self.context.ok():
            rclpy.init(args=params_arguments([params_file]), context=self.context,
                       signal_handler_options=SignalHandlerOptions.NO)
        self.executor = EventsExecutor(context=self.context)
        self.side_executor = None if lockstep else EventsExecutor(context=self.context)
        self.fast = None if lockstep else FastPath.enable(self.context, [
            topics.resolve(ns, name) for ns in self.namespaces for name in FAST_TOPICS])
        self.actuators, self.children, self.side_thread = {}, [], None
        try:
            self._build(specs, params_file, overrides or {}, actuator_params or {})
        except (ValueError, VtsError) as error:     # a node refused a parameter
            self.close()           # the nodes made so far, and the children started
            raise RefusedParameterError(str(error)) from None
        except BaseException:
            self.close()
            raise
        self.nodes = self.actuators[self.namespaces[0]]
        enlarge_receive_buffers(next(iter(self.nodes.values())).get_logger().warning)

    def _build(self, specs, params_file, overrides, actuator_params):
        lockstep = self.lockstep
        for index, namespace in enumerate(self.namespaces):
            nodes = self.actuators[namespace] = {}
            for spec in specs:
                if not lockstep and spec.name in OWN_PROCESS:
                    self._spawn(spec, namespace, [params_file, actuator_params.get(namespace)])
                    continue
                values = {**node_parameters(spec, lockstep, self.namespaces, index),
                          **overrides.get(spec.name, {}),
                          **overrides.get(topics.resolve(namespace, spec.name), {})}
                extra = actuator_params.get(namespace)
                node = spec.load()(context=self.context, namespace=namespace,
                                   enable_rosout=lockstep,     # real time: nodes/rosout.py
                                   cli_args=params_arguments([extra]),
                                   parameter_overrides=[Parameter(k, value=v)
                                                        for k, v in values.items()])
                nodes[spec.name] = node
                self._executor_for(spec.name).add_node(node)
            if not lockstep and 'link_controller' in nodes:
                nodes['link_controller'].intake.start()     # real time: known before a state

    def _spawn(self, spec, namespace, params_files):
        from vts_control.bringup.processes import node_command
        # the process may be on SCHED_FIFO (--rt-priority): its nodes in other processes are not
        self.children.append(subprocess.Popen(
            node_command(spec, self.lockstep, params_files, namespace, self.namespaces),
            env={**os.environ, 'ROS_DOMAIN_ID': str(self.context.get_domain_id())},
            preexec_fn=normal_scheduling))

    def _executor_for(self, name):
        if self.side_executor is None or name in FAST_PATH:
            return self.executor
        return self.side_executor

    def add_side_node(self, node):
        """Add a node off the 1 kHz path (a recorder, a tool's node)."""
        (self.side_executor or self.executor).add_node(node)

    def sims(self):
        """Return the simulators, the clock master last (followers must start first)."""
        return [self.actuators[ns]['vts_sim_node'] for ns in reversed(self.namespaces)
                if 'vts_sim_node' in self.actuators.get(ns, {})]

    def connect(self, timeout=30.0, ready=None):
        """
        Spin until every edge is matched; return the topics still missing (empty: ok).

        ``ready``: a further condition to wait for (such as a recorder that has matched
        every publisher), so that nothing misses the first step.
        """
        monitor = self.nodes['vts_sim_node']
        done = Future()

        def missing():
            return [topic for topic in unmatched_edges(monitor, self.namespaces, self.edges,
                                                       self.lockstep)
                    if not self._matched_inside(topic)] + self._commands_untaken(monitor)

        def check():
            if not missing() and (ready is None or ready()) and not done.done():
                done.set_result(True)
        timer = monitor.create_timer(0.01, check)
        self._start_side_thread()
        self.executor.spin_until_future_complete(done, timeout_sec=timeout)
        monitor.destroy_timer(timer)
        left = missing()
        if not left and ready is not None and not ready():
            left = ['the ready condition (every recorded publisher matched)']
        return left

    def _commands_untaken(self, monitor):
        """
        Real time: the command topics nobody takes yet (the link controllers' intakes).

        Each link controller's intake process subscribes to them once it is up (1-2 s of
        start-up, beside the clock if it ran already); the clock waits for it, so that a
        command sent once the graph runs is taken, and the start-up costs the tick nothing.
        """
        if self.lockstep:
            return []
        return [name for ns, nodes in self.actuators.items() if 'link_controller' in nodes
                for name in (topics.resolve(ns, topics.MULTISINE),
                             topics.resolve(ns, topics.TRAJECTORY))
                if monitor.count_subscribers(name) == 0]

    def _matched_inside(self, topic):
        """Tell whether the fast path carries ``topic`` between nodes of this process."""
        fast = self.fast
        return fast is not None and topic in fast.names and bool(
            fast.publishers[topic] and fast.subscribers[topic])

    def _start_side_thread(self):
        if self.side_executor is None or self.side_thread is not None:
            return
        short_gil_switch()
        stop = self.side_stop = Future()

        def spin_side():
            normal_scheduling()           # a no-op unless the process is on SCHED_FIFO
            spin_until(self.side_executor, stop)
        self.side_thread = threading.Thread(target=spin_side, name='vts_side_executor',
                                            daemon=True)
        self.side_thread.start()

    def start_clock(self):
        """Let every simulator start stepping (the clock master last), the heap frozen first."""
        freeze_heap()
        for sim in self.sims():
            sim.begin()

    def run(self, duration=None):
        """Spin until SIGINT/SIGTERM (or ``duration`` s); then return for a clean stop."""
        stop = Future()
        previous = install_stop_signals(stop)
        try:
            spin_until_stopped(self.executor, self.nodes['vts_sim_node'], stop, duration)
        except ExternalShutdownException:
            pass
        finally:
            for sig, handler in previous.items():
                signal.signal(sig, handler)

    def close(self):
        """Destroy every node and shut the context down."""
        if self.side_thread is not None:
            self.side_stop.set_result(True)
            self.side_executor.wake()
            self.side_thread.join(timeout=5.0)
        for executor in (self.executor, self.side_executor):
            if executor is not None:
                executor.shutdown(timeout_sec=5.0)
        if self.fast is not None:             # real time: the ticks stop and the status
            for sim in self.sims():           # lines go out while the outbox still writes,
                sim.clock.stop()              # and its writes end before their publishers
            for nodes in self.actuators.values():
                for node in nodes.values():
                    node.guard.close()
            FastPath.disable(self.context)    # closes the outbox: its writes are out
        for nodes in self.actuators.values():
            for node in nodes.values():
                destroy(node)
        self.context.try_shutdown()
        for child in self.children:       # the processes this graph started, by PID; SIGTERM,
            if child.poll() is None:      # which a child still importing dies of quietly
                child.send_signal(signal.SIGTERM)
        for child in self.children:
            try:
                child.wait(timeout=10.0)
            except subprocess.TimeoutExpired:
                child.kill()
                child.wait()
