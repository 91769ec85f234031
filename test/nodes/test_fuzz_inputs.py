"""
Bad input through ROS, on every input topic of the node set (hypothesis, raw bytes too).

The full graph runs in lock-step, tracking a sine, while a second publisher sends fuzzed
messages — well-formed ones with hostile values, and raw bytes (random, or a valid message
with bytes flipped) — to one topic at a time. For every input: no node dies (the graph keeps
stepping and no callback raised), no non-finite value reaches the state or a motor
command, and every message a node refuses is reported on that node's ``~/status``.
"""

import math

from fuzz_cases import (
    DOCUMENTS, FUZZ, JOINT_STATES, PLAN_TONES, PLANS, raw, refused_or_fine, TONES, TRAJECTORIES)
from hypothesis import given
import pytest
from rclpy.qos import QoSProfile
from ros_harness import GraphDriver, RosHarness
from sensor_msgs.msg import JointState
from std_msgs.msg import String
from trajectory_msgs.msg import JointTrajectory

from vts_control.nodes.cdr import decode_joint_state
from vts_control.nodes.link_controller import LinkControllerNode
from vts_control.nodes.stiffness_controller import StiffnessControllerNode
from vts_control.nodes.tone_estimator import ToneEstimatorNode
from vts_sim_node.node import VtsSimNode

QOS = QoSProfile(depth=1000)
#: one graph for the module, and a last test that checks it after the fuzz: one worker
pytestmark = pytest.mark.xdist_group('fuzz_inputs')


class Graph(GraphDriver):
    """The node set in lock-step with probes on the outputs and one fuzzing publisher."""

    def __init__(self, harness):
        """Start the graph tracking 5 deg at 1.6 Hz with adaptation on."""
        self.harness = harness
        self.sim = harness.add(VtsSimNode, **{'lockstep.wait_timeout': 0.05})
        self.nodes = [self.sim, harness.add(LinkControllerNode), harness.add(ToneEstimatorNode),
                      harness.add(StiffnessControllerNode, enabled=True)]
        self.outputs = {topic: [] for topic in ('/vts/joint_states', '/vts/drive/command',
                                                '/vts/bearing/command')}
        for topic, store in self.outputs.items():
            harness.probe_node.create_subscription(JointState, topic, store.append, QOS,
                                                   raw=True)
        self.statuses = {node.get_name(): harness.probe(
            String, f'/vts/{node.get_name()}/status', QOS) for node in self.nodes}
        self.fuzzers = {}
        self.attach(harness)
        assert self.send({'components': [{'amplitude_deg': 5, 'frequency': 1.6}]}).startswith(
            'accepted')

    def fuzz(self, topic, kind, message, consumer):
        """
        Publish one message (or bytes) to ``consumer``; return its status lines about it.

        A message the consumer refuses must be reported on its ``~/status``; an accepted one
        (a valid tone, say) is not, and the graph simply steps on.
        """
        if topic not in self.fuzzers:
            self.fuzzers[topic] = self.harness.probe_node.create_publisher(kind, topic, QOS)
            self.harness.wait_until(lambda: self.fuzzers[topic].get_subscription_count() > 0)
            # messages of the topic fuzzed before may still be on their way: let them land
            step = self.sim.step
            assert self.harness.wait_until(lambda: self.sim.step > step + 100, timeout=20.0)
            for store in self.outputs.values():
                store.clear()
        node = next(n for n in self.nodes if n.get_name() == consumer)
        status = self.statuses[consumer]

        def refused():
            return sum(node.guard.rejected.values()) + getattr(node, 'counts', {}).get(
                'rejected', 0)
        before, count, step = len(status.messages), refused(), self.sim.step
        self.fuzzers[topic].publish(message)
        assert self.harness.wait_until(
            lambda: len(status.messages) > before or (self.sim.step > step + 20
                                                      and refused() == count), timeout=20.0)
        assert self.harness.wait_until(lambda: refused() == count or len(status.messages) >=
                                       before + refused() - count, timeout=20.0)
        assert all(n.guard.errors == 0 for n in self.nodes), [
            (n.get_name(), n.guard.errors) for n in self.nodes]
        self.check_outputs(exclude=topic)
        return [m.data for m in status.messages[before:]]

    def check_outputs(self, exclude=None):
        """No non-finite value went out on the state and command topics, nor into the plant."""
        for topic, store in self.outputs.items():
            if topic != exclude:        # the fuzzed topic also carries the fuzzer's messages
                for data in store:
                    msg = decode_joint_state(data)
                    values = msg.position + msg.velocity + msg.effort[1:]
                    assert all(math.isfinite(v) for v in values), (topic, msg)
            store.clear()
        actuator = self.sim.actuator
        assert all(math.isfinite(actuator.newest(axis)) for axis in ('drive', 'bearing'))
        state = actuator.plant.state
        names = ('q_l', 'v_l', 'q_a', 'v_a', 'q_s', 'i_a', 'i_s')
        assert all(math.isfinite(getattr(state, name)) for name in names)

    def check_alive(self):
        """No callback raised, the clock runs, no non-finite value went out."""
        assert all(node.guard.errors == 0 for node in self.nodes), [
            (node.get_name(), node.guard.errors) for node in self.nodes]
        step = self.sim.step
        assert self.harness.wait_until(lambda: self.sim.step > step + 5, timeout=20.0)
        self.check_outputs()


@pytest.fixture(scope='module')
def graph():
    with RosHarness() as harness:
        yield Graph(harness)


@FUZZ
@given(JOINT_STATES | raw(JOINT_STATES))
def test_joint_states_to_the_controllers(graph, message):
    lines = graph.fuzz('/vts/joint_states', JointState, message, 'link_controller')
    assert refused_or_fine(lines), lines


@FUZZ
@given(JOINT_STATES | raw(JOINT_STATES))
def test_drive_commands_to_the_sim(graph, message):
    lines = graph.fuzz('/vts/drive/command', JointState, message, 'vts_sim_node')
    assert refused_or_fine(lines), lines


@FUZZ
@given(JOINT_STATES | raw(JOINT_STATES))
def test_bearing_commands_to_the_sim(graph, message):
    lines = graph.fuzz('/vts/bearing/command', JointState, message, 'vts_sim_node')
    assert refused_or_fine(lines), lines


@FUZZ
@given(DOCUMENTS | raw(DOCUMENTS))
def test_multisine_documents_to_the_link_controller(graph, message):
    lines = graph.fuzz('/vts/trajectory/multisine', String, message, 'link_controller')
    assert lines and refused_or_fine(lines), lines


@FUZZ
@given(TRAJECTORIES | raw(TRAJECTORIES))
def test_sampled_trajectories_to_the_link_controller(graph, message):
    lines = graph.fuzz('/vts/trajectory', JointTrajectory, message, 'link_controller')
    assert lines and refused_or_fine(lines), lines


@FUZZ
@given(JOINT_STATES | raw(JOINT_STATES))
def test_link_reference_to_the_tone_estimator(graph, message):
    lines = graph.fuzz('/vts/link_reference', JointState, message, 'tone_estimator')
    assert refused_or_fine(lines), lines


@FUZZ
@given(TONES | raw(TONES))
def test_dominant_tones_to_the_stiffness_controller(graph, message):
    lines = graph.fuzz('/vts/dominant_tone', JointState, message, 'stiffness_controller')
    assert refused_or_fine(lines), lines


def fuzz_preview(graph, topic, kind, messages):
    """Fuzz a preview topic; the stiffness controller must have refused some of it."""
    @FUZZ
    @given(messages | raw(messages))
    def fuzz(message):
        lines = graph.fuzz(topic, kind, message, 'stiffness_controller')
        assert refused_or_fine(lines), lines
    fuzz()
    stiffness = next(n for n in graph.nodes if n.get_name() == 'stiffness_controller')
    assert stiffness.guard.rejected.get(topic, 0) > 0, stiffness.guard.rejected


def test_planned_points_to_the_stiffness_controller(graph):
    fuzz_preview(graph, '/vts/link_plan', JointTrajectory, PLANS)


def test_planned_tones_to_the_stiffness_controller(graph):
    fuzz_preview(graph, '/vts/link_plan/tones', JointState, PLAN_TONES)


def test_after_the_fuzz_every_node_is_alive_and_nothing_non_finite_went_out(graph):
    graph.check_alive()
    assert graph.sim.step > 1000
