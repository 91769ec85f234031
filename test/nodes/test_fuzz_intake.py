"""
Bad commands through ROS in real time, where the link controller's intake process takes them.

The lock-step fuzz (``test_fuzz_inputs.py``) reaches the controller's own subscriptions; in
real time the command topics are the intake process's (:mod:`vts_control.nodes.
intake_worker`). Here the simulator ticks on the wall clock and every fuzzed command must be
answered on the controller's ``~/status`` (accepted, or refused with why), no callback may
raise, the intake process must live on, and no non-finite drive command may go out.

Raw bytes here are never empty: a 0-byte serialized sample on a reliable topic never reaches
a reader in another process, and the writer's later samples stall behind it (Fast DDS, seen
2026-12-22; the same writer's next valid message never arrived, a new writer's did). That is
the sender's stream, not the intake: in one process the lock-step fuzz sends them too.

The messages go in batches of :data:`BATCH` (a round trip through the intake process and
the controller's next state takes 10-30 ms; one per message made these the suite's slowest
tests): each batch waits for one answer per message, and the last test checks that every
message had exactly one (an answer is a line that starts with ``accepted`` or ``rejected``;
an empty sample after the fuzz, answered last, proves nothing is still on its way).
"""

import math

from fuzz_cases import DOCUMENTS, EXAMPLES, FUZZ, raw, refused_or_fine, TRAJECTORIES
from hypothesis import given, settings
from hypothesis import strategies as st
import pytest
from rclpy.qos import QoSProfile
from ros_harness import RosHarness
from sensor_msgs.msg import JointState
from std_msgs.msg import String
from trajectory_msgs.msg import JointTrajectory

from vts_control.nodes.cdr import decode_joint_state
from vts_control.nodes.hold_controller import HoldController
from vts_control.nodes.link_controller import LinkControllerNode
from vts_sim_node.node import VtsSimNode

QOS = QoSProfile(depth=1000)
BATCH = 10
ANSWERS = ('accepted', 'rejected')
#: one graph for the module, and a last test that checks it after the fuzz: one worker
pytestmark = pytest.mark.xdist_group('fuzz_intake')


class Intake:
    """A real-time graph: the simulator, the link controller (its intake process), a hold."""

    def __init__(self, harness):
        """Start it and wait until the intake process listens."""
        self.harness = harness
        harness.add(VtsSimNode, mode='realtime')
        self.link = harness.add(LinkControllerNode)
        self.nodes = [self.link, harness.add(HoldController, axes=['bearing'])]
        self.commands = []
        harness.probe_node.create_subscription(JointState, '/vts/drive/command',
                                               self.commands.append, QOS, raw=True)
        self.status = harness.probe(String, '/vts/link_controller/status', QOS)
        self.states = harness.probe(JointState, '/vts/joint_states')    # wakes the waits
        self.fuzzers = {}
        self.sent, self.counted = 0, (0, 0)     # messages; (status lines seen, answers)

    def fuzz(self, topic, kind, messages):
        """Publish all of ``messages``; return the controller's lines until each is answered."""
        if topic not in self.fuzzers:
            self.fuzzers[topic] = self.harness.probe_node.create_publisher(kind, topic, QOS)
            assert self.states.wait_for(
                lambda m: self.fuzzers[topic].get_subscription_count() > 0, timeout=30.0)
        before = len(self.status.messages)
        for message in messages:
            self.fuzzers[topic].publish(message)
        self.sent += len(messages)
        assert self.states.wait_for(lambda m: self.answers() >= self.sent, timeout=30.0), (
            f'{self.sent - self.answers()} of the last {len(messages)} messages unanswered')
        assert all(node.guard.errors == 0 for node in self.nodes)
        drive = [decode_joint_state(data).effort for data in self.commands]
        self.commands.clear()
        assert all(math.isfinite(value) for effort in drive for value in effort)
        return [m.data for m in self.status.messages[before:]]

    def answers(self):
        """Count the accepted/rejected lines ``~/status`` has carried so far."""
        lines = self.status.messages
        self.counted = (len(lines), self.counted[1] + sum(
            m.data.startswith(ANSWERS) for m in lines[self.counted[0]:]))
        return self.counted[1]


@pytest.fixture(scope='module')
def intake():
    with RosHarness() as harness:
        yield Intake(harness)


def batches(messages):
    """Batches of :data:`BATCH` messages: :data:`EXAMPLES` messages in all."""
    return st.lists(messages, min_size=BATCH, max_size=BATCH)


@settings(FUZZ, max_examples=EXAMPLES // BATCH)
@given(batches(DOCUMENTS | raw(DOCUMENTS).filter(len)))
def test_multisine_documents_to_the_intake_process(intake, messages):
    lines = intake.fuzz('/vts/trajectory/multisine', String, messages)
    assert refused_or_fine(lines), lines


@settings(FUZZ, max_examples=EXAMPLES // BATCH)
@given(batches(TRAJECTORIES | raw(TRAJECTORIES).filter(len)))
def test_sampled_trajectories_to_the_intake_process(intake, messages):
    lines = intake.fuzz('/vts/trajectory', JointTrajectory, messages)
    assert refused_or_fine(lines), lines


def test_the_intake_process_lives_on_after_the_fuzz(intake):
    # the process starts at the controller's first state (this test may also run alone)
    assert intake.states.wait_for(lambda m: intake.link.intake.worker is not None, 30.0)
    worker = intake.link.intake.worker.result(timeout=30.0)
    assert worker.submit(int).result(timeout=10.0) == 0
    assert intake.link.guard.errors == 0
    # one answer per message: the last one sent on each topic is answered last there
    for topic, kind in (('/vts/trajectory/multisine', String()),
                        ('/vts/trajectory', JointTrajectory())):
        lines = intake.fuzz(topic, type(kind), [kind])
        assert lines[-1].startswith('rejected'), lines
    assert intake.answers() == intake.sent, (intake.answers(), intake.sent)
