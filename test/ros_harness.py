"""
Launch-free test harness: a private rclpy Context and ROS_DOMAIN_ID per test.

Nodes are created in the harness's context with parameter overrides and added to one
EventsExecutor. The graph runs while a test waits: ``wait_for`` spins the executor in the
calling thread until a future completes (set by a subscription callback once the condition
holds) or the timeout passes — no bare sleeps, no polling. (Spinning in the test's own
thread, in finite slices, also matters: rclpy 7.1's EventsExecutor fires no timers when it
spins without a timeout, see ``vts_control/nodes/runner.py``.)
"""

import itertools
import math
import os

import numpy as np
import rclpy
from rclpy.experimental import EventsExecutor
from rclpy.parameter import Parameter
from rclpy.qos import QoSProfile
from rclpy.task import Future
from sensor_msgs.msg import JointState
from state_views import LazyStates
from vts_control.nodes.runner import destroy, spin_until
from vts_control.nodes.topics import DEFAULT_NAMESPACE

_DOMAINS = itertools.count()


def next_domain_id():
    """
    Return a domain id not used by an earlier test of this process (nor by another worker).

    Under ``pytest -n 2`` (pytest-xdist) worker ``gwK`` draws from its own hundred,
    1 + 100 K .. 100 + 100 K, so two graphs running at once never share a domain; alone,
    from 1..200.
    """
    worker = os.environ.get('PYTEST_XDIST_WORKER', '')
    first, span = (1 + 100 * int(worker[2:]), 100) if worker.startswith('gw') else (1, 200)
    return first + (os.getpid() * 7 + next(_DOMAINS)) % span


class TopicProbe:
    """Collects the messages of one topic; the harness re-checks waits on each message."""

    def __init__(self, harness, msg_type, topic, qos=None):
        """Subscribe the harness's probe node to ``topic`` (JointStates raw, read as views)."""
        self.harness = harness
        raw = msg_type is JointState
        self.messages = LazyStates() if raw else []
        harness.probe_node.create_subscription(msg_type, topic, self._on_message,
                                               qos or QoSProfile(depth=1000), raw=raw)

    def _on_message(self, msg):
        self.messages.append(msg)
        self.harness.check_waits()

    def wait_for(self, predicate, timeout=10.0):
        """Run the graph until ``predicate(messages)`` holds; return whether it did."""
        return self.harness.wait_until(lambda: predicate(self.messages), timeout)

    def wait_count(self, count, timeout=10.0):
        """Run the graph until at least ``count`` messages arrived."""
        return self.wait_for(lambda m: len(m) >= count, timeout)


class RosHarness:
    """One test's ROS world: context, domain, nodes and executor."""

    def __init__(self, domain_id=None):
        """Initialise a private context on a fresh domain id."""
        self.domain_id = next_domain_id() if domain_id is None else domain_id
        self.context = rclpy.Context()
        rclpy.init(context=self.context, domain_id=self.domain_id)
        self.executor = EventsExecutor(context=self.context)
        self.nodes = []
        self._wait = None
        self.probe_node = self.add(lambda **kw: rclpy.create_node('test_probe', **kw),
                                   namespace='/')

    def add(self, factory, namespace=DEFAULT_NAMESPACE, **parameters):
        """
        Create a node in this context with parameter overrides and add it to the executor.

        Nodes go into the actuator namespace ``/vts`` unless told otherwise, as ``vts up``
        puts them, so the tests see the topics users know.
        """
        overrides = [Parameter(name, value=value) for name, value in parameters.items()]
        node = factory(context=self.context, namespace=namespace,
                       parameter_overrides=overrides)
        self.nodes.append(node)
        self.executor.add_node(node)
        return node

    def probe(self, msg_type, topic, qos=None):
        """Return a :class:`TopicProbe` on ``topic``."""
        return TopicProbe(self, msg_type, topic, qos)

    def check_waits(self):
        """Complete the pending wait if its condition now holds (called from callbacks)."""
        if self._wait is not None:
            condition, future = self._wait
            if not future.done() and condition():
                future.set_result(True)

    def wait_until(self, condition, timeout=10.0):
        """Spin the executor until ``condition()`` holds or ``timeout`` s pass."""
        if condition():
            return True
        future = Future()
        self._wait = (condition, future)
        try:
            spin_until(self.executor, future, timeout)
        finally:
            self._wait = None
        return future.done() or condition()

    def wait_for_graph(self, condition, timeout=10.0):
        """
        Like :meth:`wait_until`, for a condition no message signals (a match, a count).

        The condition is checked every 20 ms while the executor spins, not only when a
        probe takes a message.
        """
        ticker = self.probe_node.create_timer(0.02, self.check_waits)
        try:
            return self.wait_until(condition, timeout)
        finally:
            self.probe_node.destroy_timer(ticker)

    def result(self, future, timeout=10.0):
        """Spin until a service or parameter-client ``future`` is done; return its result."""
        future.add_done_callback(lambda _: self.check_waits())
        assert self.wait_until(future.done, timeout=timeout), 'no answer from the service'
        return future.result()

    def spin_for(self, duration):
        """Run the graph for ``duration`` s of wall time (for negative checks only)."""
        spin_until(self.executor, Future(), duration)

    def remove(self, node):
        """Stop and destroy one node (e.g. to simulate a crash of a controller)."""
        self.executor.remove_node(node)
        self.nodes.remove(node)
        node.destroy_node()

    def __enter__(self):
        """Use as ``with RosHarness() as harness:``; it is closed on the way out."""
        return self

    def __exit__(self, *exc_info):
        """Close the harness (:meth:`close`), whatever ended the block."""
        self.close()

    def close(self):
        """Shut down the executor, destroy every node, shut down the context."""
        self.executor.shutdown(timeout_sec=5.0)
        for node in self.nodes:
            destroy(node)
        self.nodes.clear()
        self.context.try_shutdown()


def stamp_ms(msg):
    """Return a message's header stamp in whole milliseconds (lock-step steps)."""
    return round(msg.header.stamp.sec * 1000 + msg.header.stamp.nanosec / 1e6)


class GraphDriver:
    """
    Drive a lock-step graph in a test: wait for sim time, send multisine documents.

    Subclasses create their nodes, then call :meth:`attach` to get the ground-truth probe,
    the link controller's answers and the command publisher.
    """

    def attach(self, harness):
        """Create the probes and the publisher; wait for the first states."""
        from std_msgs.msg import String
        self.harness = harness
        self.truth = harness.probe(JointState, '/vts/ground_truth')
        self.status = harness.probe(String, '/vts/link_controller/status')
        self.publisher = harness.probe_node.create_publisher(
            String, '/vts/trajectory/multisine', 10)
        assert self.truth.wait_count(10, timeout=20.0)

    #: the ground truth's fields by name: (JointState field, index), topics.md
    TRUTH = {'link': ('position', 0), 'drive': ('position', 1), 'torque': ('effort', 1)}

    def truth_series(self, start=0.0, end=math.inf, names=('link', 'torque')):
        """Return (t, *the named ground-truth columns) of the states in [start, end) s."""
        fields = [self.TRUTH[name] for name in names]
        rows = [(stamp_ms(m) / 1e3, *(getattr(m, f)[i] for f, i in fields))
                for m in self.truth.messages if start * 1e3 <= stamp_ms(m) < end * 1e3]
        return tuple(np.array(column) for column in zip(*rows))

    def until(self, seconds, timeout=180.0):
        """Run the graph until sim time ``seconds``."""
        assert self.truth.wait_for(lambda m: m and stamp_ms(m[-1]) >= seconds * 1000,
                                   timeout=timeout)

    def send(self, document):
        """Send a multisine document (a dict or text); return the link controller's answer."""
        import json
        from std_msgs.msg import String
        count = len(self.status.messages)
        text = document if isinstance(document, str) else json.dumps(document)
        self.publisher.publish(String(data=text))
        return self.answer(count)

    def reset(self, namespace='/vts', node='link_controller'):
        """Call ``node``'s ``~/reset``; return the response."""
        from std_srvs.srv import Trigger
        client = self.harness.probe_node.create_client(Trigger, f'{namespace}/{node}/reset')
        assert client.wait_for_service(timeout_sec=10.0)
        future = client.call_async(Trigger.Request())
        assert self.harness.wait_until(future.done, timeout=10.0)
        return future.result()

    def answer(self, count, timeout=10.0):
        """Return the first accepted/rejected answer on ~/status after message ``count``."""
        def answers(messages):
            return [m.data for m in messages[count:]
                    if m.data.startswith(('accepted', 'rejected: '))]
        assert self.status.wait_for(answers, timeout=timeout), 'no answer: node died?'
        return answers(self.status.messages)[0]
