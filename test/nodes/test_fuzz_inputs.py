"""
Bad input through ROS, on every input topic of the node set (hypothesis, raw bytes too).

The full graph runs in lock-step, tracking a sine, while a second publisher sends fuzzed
messages — well-formed ones with hostile values, and raw bytes (random, or a valid message
with bytes flipped) — to one topic at a time. For every input: no node dies (the graph keeps
stepping and no callback raised), no non-finite value reaches the state or a motor
command, and every message a node refuses is reported on that node's ``~/status``.
"""

import math

from hypothesis import given, HealthCheck, settings, strategies as st
import pytest
from rclpy.qos import QoSProfile
from rclpy.serialization import serialize_message
from ros_harness import GraphDriver, RosHarness
from sensor_msgs.msg import JointState
from std_msgs.msg import String
from trajectory_msgs.msg import JointTrajectory, JointTrajectoryPoint

from vts_control.nodes.cdr import decode_joint_state
from vts_control.nodes.link_controller import LinkControllerNode
from vts_control.nodes.stiffness_controller import StiffnessControllerNode
from vts_control.nodes.tone_estimator import ToneEstimatorNode
from vts_sim_node.node import VtsSimNode

EXAMPLES = 1000
QOS = QoSProfile(depth=1000)
FLOATS = st.floats(allow_nan=True, allow_infinity=True) | st.sampled_from(
    [0.0, 0.2, -1e308, 1e308, 5e-324])
NAMES = st.lists(st.sampled_from(['link', 'drive', 'bearing', '', 'elbow', 'drive ']) |
                 st.text(max_size=6), max_size=5)
STAMPS = st.tuples(st.integers(-2 ** 31, 2 ** 31 - 1), st.integers(0, 999_999_999))


def joint_state(names, position, velocity, effort, stamp):
    msg = JointState(name=names, position=position, velocity=velocity, effort=effort)
    msg.header.stamp.sec, msg.header.stamp.nanosec = stamp
    return msg


JOINT_STATES = st.builds(joint_state, NAMES, st.lists(FLOATS, max_size=4),
                         st.lists(FLOATS, max_size=4), st.lists(FLOATS, max_size=4), STAMPS)
TONES = st.builds(joint_state, st.lists(st.sampled_from(
    ['frequency', 'amplitude', 'phase', 'power_share', 'confidence', 'valid', 'x']),
    max_size=7), st.lists(FLOATS, max_size=7), st.just([]), st.just([]), STAMPS)
DOCUMENTS = st.builds(String, data=st.text(max_size=200) | st.sampled_from([
    '[' * 5000, '{"components": [{"amplitude_deg": 1e400, "frequency": 1}]}',
    '{"components": [{"amplitude_deg": ' + '9' * 400 + ', "frequency": 1.6}]}',
    'components: [{amplitude_deg: .nan, frequency: 1.6}]', '{"stop": "yes"}',
    '{"components": [{"amplitude_deg": 5, "frequency": 1.6}], "start": -1}']))


def trajectory(names, times, positions):
    msg = JointTrajectory(joint_names=names)
    for t, p in zip(times, positions):
        point = JointTrajectoryPoint(positions=p)
        point.time_from_start.sec = t % 100
        msg.points.append(point)
    return msg


TRAJECTORIES = st.builds(trajectory, NAMES, st.lists(st.integers(0, 10 ** 6), max_size=6),
                         st.lists(st.lists(FLOATS, max_size=2), max_size=6))


def plan(names, times, positions, stamp):
    msg = trajectory(names, times, positions)
    msg.header.stamp.sec, msg.header.stamp.nanosec = stamp
    return msg


#: the link controller's preview, ``link_plan``: its points, and a multisine's exact tones
PLANS = st.builds(plan, st.just(['link']) | NAMES,
                  st.lists(st.integers(0, 10 ** 6), max_size=8) | st.just(list(range(8))),
                  st.lists(st.lists(FLOATS, min_size=1, max_size=2), max_size=8), STAMPS)
PLAN_TONES = st.builds(joint_state, st.lists(st.sampled_from(
    ['tone_0', 'tone_1', 'ramp', 'duration', 'x']), max_size=5) | st.just(
    ['tone_0', 'ramp', 'duration']), st.lists(FLOATS, max_size=5), st.lists(FLOATS, max_size=5),
    st.lists(FLOATS, max_size=5), STAMPS)


def raw(messages):
    """Raw bytes: random, or a valid serialized message with a few bytes flipped."""
    def flip(message, data):
        blob = bytearray(serialize_message(message))
        for position, value in data:
            if blob:
                blob[position % len(blob)] = value
        return bytes(blob)
    return st.binary(max_size=300) | st.builds(flip, messages, st.lists(
        st.tuples(st.integers(0, 10 ** 6), st.integers(0, 255)), min_size=1, max_size=6))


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


FUZZ = settings(max_examples=EXAMPLES, deadline=None, suppress_health_check=[
    HealthCheck.function_scoped_fixture, HealthCheck.too_slow, HealthCheck.data_too_large])


def _refused_or_fine(lines):
    return all(line.startswith(('rejected', 'clamped', 'more than one publisher', 'accepted',
                                'FAULT', 'tone ', 'adapting', 'estimate', 'stiffness: '))
               for line in lines)


@FUZZ
@given(JOINT_STATES | raw(JOINT_STATES))
def test_joint_states_to_the_controllers(graph, message):
    lines = graph.fuzz('/vts/joint_states', JointState, message, 'link_controller')
    assert _refused_or_fine(lines), lines


@FUZZ
@given(JOINT_STATES | raw(JOINT_STATES))
def test_drive_commands_to_the_sim(graph, message):
    lines = graph.fuzz('/vts/drive/command', JointState, message, 'vts_sim_node')
    assert _refused_or_fine(lines), lines


@FUZZ
@given(JOINT_STATES | raw(JOINT_STATES))
def test_bearing_commands_to_the_sim(graph, message):
    lines = graph.fuzz('/vts/bearing/command', JointState, message, 'vts_sim_node')
    assert _refused_or_fine(lines), lines


@FUZZ
@given(DOCUMENTS | raw(DOCUMENTS))
def test_multisine_documents_to_the_link_controller(graph, message):
    lines = graph.fuzz('/vts/trajectory/multisine', String, message, 'link_controller')
    assert lines and _refused_or_fine(lines), lines


@FUZZ
@given(TRAJECTORIES | raw(TRAJECTORIES))
def test_sampled_trajectories_to_the_link_controller(graph, message):
    lines = graph.fuzz('/vts/trajectory', JointTrajectory, message, 'link_controller')
    assert lines and _refused_or_fine(lines), lines


@FUZZ
@given(JOINT_STATES | raw(JOINT_STATES))
def test_link_reference_to_the_tone_estimator(graph, message):
    lines = graph.fuzz('/vts/link_reference', JointState, message, 'tone_estimator')
    assert _refused_or_fine(lines), lines


@FUZZ
@given(TONES | raw(TONES))
def test_dominant_tones_to_the_stiffness_controller(graph, message):
    lines = graph.fuzz('/vts/dominant_tone', JointState, message, 'stiffness_controller')
    assert _refused_or_fine(lines), lines


def fuzz_preview(graph, topic, kind, messages):
    """Fuzz a preview topic; the stiffness controller must have refused some of it."""
    @FUZZ
    @given(messages | raw(messages))
    def fuzz(message):
        lines = graph.fuzz(topic, kind, message, 'stiffness_controller')
        assert _refused_or_fine(lines), lines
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
