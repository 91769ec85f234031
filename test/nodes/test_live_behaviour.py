"""
Live parameters change what the node does (issue 14), shown by lock-step A/B runs.

The full graph tracks 5 deg at 1.6 Hz from a detuned K_s = 56.3 N*m/rad with adaptation on.
The sim holds its clock at 1.0 s (``lockstep.pause_at``); run B sets one live parameter there
through the node's parameter service, both runs then send 7 deg at 2.0 Hz and go on to
2.5 s. Lock-step repeats bit for bit, so the node's output before the pause is identical in
A and B, and it differs after it: the change took effect at run time. One parameter per live
group (``test_live_parameters.py`` checks every parameter's validation and application).
"""

import pytest
from rclpy.parameter import Parameter
from rclpy.parameter_client import AsyncParameterClient
from ros_harness import GraphDriver, RosHarness, stamp_ms
from sensor_msgs.msg import JointState

from vts_control.nodes.link_controller import LinkControllerNode
from vts_control.nodes.stiffness_controller import StiffnessControllerNode
from vts_control.nodes.tone_estimator import ToneEstimatorNode
from vts_sim_node.node import VtsSimNode

PAUSE, END = 1.0, 2.5                       # s of sim time
OUTPUT = {'link_controller': '/vts/drive/command',
          'stiffness_controller': '/vts/bearing/command',
          'tone_estimator': '/vts/dominant_tone'}
SINE = {'components': [{'amplitude_deg': 5, 'frequency': 1.6}], 'ramp': 0.5}
NEXT = {'components': [{'amplitude_deg': 7, 'frequency': 2.0}]}     # the default ramp


class AB(GraphDriver):
    """One run of the graph; ``change`` = (node, parameter, value) set at the pause."""

    def __init__(self, harness, change=None):
        """Run to :data:`END` and keep every node's output."""
        self.harness = harness
        self.sim = harness.add(VtsSimNode, **{'initial.bearing_position': 15.0 / 56.3,
                                              'lockstep.pause_at': PAUSE})
        harness.add(LinkControllerNode)
        harness.add(ToneEstimatorNode)
        harness.add(StiffnessControllerNode, enabled=True)
        self.outputs = {name: harness.probe(JointState, topic) for name, topic in OUTPUT.items()}
        self.attach(harness)
        assert self.send(SINE).startswith('accepted')
        self.until(PAUSE)
        assert harness.wait_until(lambda: self.sim.step == round(PAUSE * 1000))
        if change is not None:
            node, name, value = change
            client = AsyncParameterClient(harness.probe_node, f'/vts/{node}')
            assert client.wait_for_services(timeout_sec=10.0)
            result = harness.result(client.set_parameters([Parameter(name, value=value)]))
            assert result.results[0].successful, result.results[0].reason
        assert self.send(NEXT).startswith('accepted')
        self.sim.set_parameters([Parameter('lockstep.pause_at', value=-1.0)])
        self.until(END)

    def output(self, node, before):
        """Return (stamp ms, values; NaN as None) of ``node``'s output before/after the pause."""
        return [(stamp_ms(m), tuple(None if v != v else v for v in (*m.position, *m.effort)))
                for m in self.outputs[node].messages
                if (stamp_ms(m) < PAUSE * 1000) == before and stamp_ms(m) <= END * 1000 - 100]


@pytest.fixture(scope='module')
def reference():
    harness = RosHarness()
    try:
        run = AB(harness)
        yield {node: (run.output(node, True), run.output(node, False)) for node in OUTPUT}
    finally:
        harness.close()


CASES = [
    ('link_controller', 'gains.link_bandwidth', 3.0),
    ('link_controller', 'gains.mode', 'classic'),
    ('link_controller', 'gains.torque_limit', 20.0),
    ('link_controller', 'supervisor.max_tracking_error', 1e-4),
    ('link_controller', 'ramp', 0.2),
    ('stiffness_controller', 'enabled', False),
    ('stiffness_controller', 'preview', False),
    ('stiffness_controller', 'pid.kp', 2000.0),
    ('stiffness_controller', 'schedule.advance', 0.5),
    ('stiffness_controller', 'supervisor.max_bearing_error', 1e-4),
    ('tone_estimator', 'tracker.update_period', 0.1),
]


@pytest.mark.parametrize('node, name, value', CASES, ids=[c[1] for c in CASES])
def test_a_live_parameter_set_at_run_time_changes_the_behaviour(
        ros, reference, node, name, value):
    run = AB(ros, (node, name, value))
    before, after = run.output(node, True), run.output(node, False)
    assert before and after
    assert before == reference[node][0], 'lock-step did not repeat before the change'
    assert after != reference[node][1], f'{name} = {value!r} changed nothing'
