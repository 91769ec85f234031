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
"""

import math

from hypothesis import given
import pytest
from rclpy.qos import QoSProfile
from ros_harness import RosHarness
from sensor_msgs.msg import JointState
from std_msgs.msg import String
from test_fuzz_inputs import _refused_or_fine, DOCUMENTS, FUZZ, raw, TRAJECTORIES
from trajectory_msgs.msg import JointTrajectory

from vts_control.nodes.cdr import decode_joint_state
from vts_control.nodes.hold_controller import HoldController
from vts_control.nodes.link_controller import LinkControllerNode
from vts_sim_node.node import VtsSimNode

QOS = QoSProfile(depth=1000)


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

    def fuzz(self, topic, kind, message):
        """Publish one message; return the controller's answer lines about it."""
        if topic not in self.fuzzers:
            self.fuzzers[topic] = self.harness.probe_node.create_publisher(kind, topic, QOS)
            assert self.states.wait_for(
                lambda m: self.fuzzers[topic].get_subscription_count() > 0, timeout=30.0)
        before = len(self.status.messages)
        self.fuzzers[topic].publish(message)
        assert self.states.wait_for(lambda m: len(self.status.messages) > before,
                                    timeout=20.0), 'no answer from the intake'
        assert all(node.guard.errors == 0 for node in self.nodes)
        drive = [decode_joint_state(data).effort for data in self.commands]
        self.commands.clear()
        assert all(math.isfinite(value) for effort in drive for value in effort)
        return [m.data for m in self.status.messages[before:]]


@pytest.fixture(scope='module')
def intake():
    harness = RosHarness()
    try:
        yield Intake(harness)
    finally:
        harness.close()


@FUZZ
@given(DOCUMENTS | raw(DOCUMENTS).filter(len))
def test_multisine_documents_to_the_intake_process(intake, message):
    lines = intake.fuzz('/vts/trajectory/multisine', String, message)
    assert _refused_or_fine(lines), lines


@FUZZ
@given(TRAJECTORIES | raw(TRAJECTORIES).filter(len))
def test_sampled_trajectories_to_the_intake_process(intake, message):
    lines = intake.fuzz('/vts/trajectory', JointTrajectory, message)
    assert _refused_or_fine(lines), lines


def test_the_intake_process_lives_on_after_the_fuzz(intake):
    worker = intake.link.intake.worker.result()
    assert worker.submit(int).result(timeout=10.0) == 0
    assert intake.link.guard.errors == 0
