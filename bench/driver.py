"""The benchmarks' user: a node that commands the graph over its topics and listens to it."""

import json
import os
import time

import rclpy
from rclpy.experimental import EventsExecutor
from rclpy.task import Future
from realtime_runs import host_steal_ms, NAMESPACE
from std_msgs.msg import String
from std_srvs.srv import SetBool
from vts_control.nodes.runner import spin_until
from vts_control.nodes.transport import ensure_localhost_discovery, use_udp_user_data


class Driver:
    """Send multisines, switch the adaptation on, keep the simulators' last diagnostics."""

    def __init__(self, domain, namespaces=(NAMESPACE,)):
        """Join ``domain`` in a context of its own, for the actuators in ``namespaces``."""
        from diagnostic_msgs.msg import DiagnosticArray
        self.context = rclpy.Context()
        ensure_localhost_discovery()        # every bench's own node too, not only its children
        use_udp_user_data()
        rclpy.init(context=self.context, domain_id=domain)
        self.node = rclpy.create_node(f'bench_driver_{os.getpid()}', context=self.context)
        self.executor = EventsExecutor(context=self.context)
        self.executor.add_node(self.node)
        self.namespaces = tuple(namespaces)
        self.diagnostics, self.history = {}, []
        #: per actuator: its link controller's status lines, its simulator's (periods,
        #: deadline misses, host steal ms) per report, its command publisher, its enable client
        self.answers = {ns: [] for ns in namespaces}
        self.sim_timeline = {ns: [] for ns in namespaces}
        self.publisher, self.enable_client = {}, {}
        for ns in namespaces:
            self.node.create_subscription(
                String, f'{ns}/link_controller/status',
                lambda msg, lines=self.answers[ns]: lines.append(msg.data), 10)
            self.publisher[ns] = self.node.create_publisher(
                String, f'{ns}/trajectory/multisine', 10)
            self.enable_client[ns] = self.node.create_client(
                SetBool, f'{ns}/stiffness_controller/enable')
        self.node.create_subscription(DiagnosticArray, '/diagnostics', self._on_diagnostics, 50)

    def _on_diagnostics(self, msg):
        for status in msg.status:
            self.diagnostics[status.name] = {kv.key: kv.value for kv in status.values}
            self.history.append((status.name, self.diagnostics[status.name]))
            namespace = status.name.rpartition('/')[0]
            if status.name.endswith('/vts_sim_node') and namespace in self.sim_timeline:
                values = self.diagnostics[status.name]
                self.sim_timeline[namespace].append((
                    int(values.get('periods', 0)), int(values.get('deadline_misses', 0)),
                    host_steal_ms()))

    def wait(self, condition, timeout, what):
        """Spin until ``condition()`` holds; raise with ``what`` after ``timeout`` s."""
        done = Future()
        timer = self.node.create_timer(0.05, lambda: condition() and not done.done()
                                       and done.set_result(True))
        try:
            if not spin_until(self.executor, done, timeout):
                raise RuntimeError(f'bench: {what} within {timeout:g} s')
        finally:
            self.node.destroy_timer(timer)

    def wait_for_graph(self, timeout=60.0):
        """Wait until every link controller listens and every simulator reports."""
        self.wait(lambda: all(self.publisher[ns].get_subscription_count() > 0
                              and self.sim_values(ns) for ns in self.namespaces),
                  timeout, 'no running graph')

    def wait_for_recorder(self, timeout=30.0):
        """Wait until the recorder subscribes to every actuator's state, truth, electrics..."""
        recorded = ('joint_states', 'ground_truth', 'motor_state', 'link_reference',
                    'stiffness/state', 'dominant_tone')

        def ready():
            return all(any(i.node_name == 'vts_recorder' for i in
                           self.node.get_subscriptions_info_by_topic(f'{ns}/{topic}'))
                       for ns in self.namespaces for topic in recorded)
        self.wait(ready, timeout, 'the recorder did not subscribe')
        self.spin(0.3)

    def send(self, components, tries=5, namespace=NAMESPACE):
        """
        Send a multisine of ``components`` until it is answered (``tries`` times, 2 s apart).

        Sent as soon as the graph runs, the first one may find the link controller's reader
        or its ``~/status`` writer not matched yet, and go unanswered.
        """
        answers = self.answers[namespace]
        count = len(answers)
        for attempt in range(tries):
            self.publisher[namespace].publish(
                String(data=json.dumps({'components': components})))
            try:
                self.wait(lambda: any(a.startswith(('accepted', 'rejected')) for a in
                                      answers[count:]), 2.0, 'no answer to the command')
                return
            except RuntimeError:
                if attempt == tries - 1:
                    raise

    def enable(self, namespace=NAMESPACE):
        """Switch the stiffness adaptation on; return the ROS time (s) it was asked at."""
        client = self.enable_client[namespace]
        assert client.wait_for_service(timeout_sec=10.0)
        asked = self.node.get_clock().now().nanoseconds * 1e-9
        reply = client.call_async(SetBool.Request(data=True))
        spin_until(self.executor, reply, 10.0)
        if not (reply.done() and reply.result().success):   # else a run would look unsettled
            raise RuntimeError(f'~/enable was not answered with success within 10 s: '
                               f'{reply.result() if reply.done() else "no answer"}')
        return asked

    def spin(self, seconds):
        """Let the graph run for ``seconds`` of wall time while listening."""
        end = time.monotonic() + seconds
        while time.monotonic() < end:
            spin_until(self.executor, Future(), min(0.5, end - time.monotonic()))

    def sim_values(self, namespace=NAMESPACE):
        """Return the actuator's simulator's last diagnostic values ({} before the first)."""
        return self.diagnostics.get(f'{namespace}/vts_sim_node', {})

    def close(self):
        """Leave the graph."""
        self.executor.shutdown(timeout_sec=2.0)
        self.node.destroy_node()
        self.context.try_shutdown()
