"""Composed bring-up: every node in this process on one EventsExecutor (a component container)."""

import signal

import rclpy
from rclpy.executors import ExternalShutdownException
from rclpy.experimental import EventsExecutor
from rclpy.parameter import Parameter
from rclpy.signals import SignalHandlerOptions
from rclpy.task import Future
from vts_control.bringup.graph import EDGES, node_parameters, NODES, unmatched_edges
from vts_control.nodes.runner import install_stop_signals, spin_until, spin_until_stopped


def _ros_args(params_file):
    return ['--ros-args', '--params-file', params_file] if params_file else []


class ComposedGraph:
    """Create the node set in one context; ``connect()`` then ``run()``."""

    def __init__(self, lockstep=True, params_file=None, overrides=None, context=None,
                 specs=NODES, edges=EDGES):
        """Create each node of ``specs`` (default :data:`NODES`) with the bring-up's parameters."""
        self.context = context or rclpy.Context()
        if not self.context.ok():
            rclpy.init(args=_ros_args(params_file), context=self.context,
                       signal_handler_options=SignalHandlerOptions.NO)
        self.executor = EventsExecutor(context=self.context)
        self.nodes, self.edges = {}, edges
        for spec in specs:
            values = {**node_parameters(spec, lockstep), **(overrides or {}).get(spec.name, {})}
            node = spec.load()(context=self.context, parameter_overrides=[
                Parameter(k, value=v) for k, v in values.items()])
            self.nodes[spec.name] = node
            self.executor.add_node(node)

    def connect(self, timeout=10.0, ready=None):
        """
        Spin until every edge is matched; return the edges still missing (empty: ok).

        ``ready``: a further condition to wait for (such as a recorder that has matched
        every publisher), so that nothing misses the first step.
        """
        monitor = self.nodes['vts_sim_node']
        done = Future()

        def check():
            if not unmatched_edges(monitor, self.edges) and (ready is None or ready()) and (
                    not done.done()):
                done.set_result(True)
        timer = monitor.create_timer(0.01, check)
        self.executor.spin_until_future_complete(done, timeout_sec=timeout)
        monitor.destroy_timer(timer)
        missing = unmatched_edges(monitor, self.edges)
        if not missing and ready is not None and not ready():
            missing = ['the ready condition (every recorded publisher matched)']
        return missing

    def start_clock(self):
        """Let the simulator start stepping."""
        self.nodes['vts_sim_node'].begin()

    def spin_until(self, future, timeout=None):
        """Run the graph until ``future`` completes or ``timeout`` s pass."""
        return spin_until(self.executor, future, timeout)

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
        self.executor.shutdown(timeout_sec=5.0)
        for node in self.nodes.values():
            node.destroy_node()
        self.context.try_shutdown()
