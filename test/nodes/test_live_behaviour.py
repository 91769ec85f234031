"""
Live parameters change what the node does (issue 14), shown by lock-step A/B runs.

The full graph tracks 5 deg at 1.6 Hz from a detuned K_s = 56.3 N*m/rad with adaptation on.
The sim holds its clock at 1.0 s (``lockstep.pause_at``); run B sets one live parameter there
through the node's parameter service, both runs then send 7 deg at 2.0 Hz and go on to
2.0 s. Lock-step repeats bit for bit, so the node's output before the pause is identical in
A and B, and it differs after it: the change took effect at run time. Every live parameter
of the three controllers (66), some on a base both runs share: the damped hold's gains in a
fault, the tracker's ``max_gap`` with states lost, the estimate-driven moves with the preview
off. ``state_timeout`` acts on wall-clock time only: its own real-time test is in
``test_live_parameters.py``, which also checks every parameter's validation and application.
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

PAUSE, END = 1.0, 2.0                       # s of sim time
#: the moves an estimate asks for are judged by ``move.*`` and ``schedule.min_confidence``:
#: in both runs of those the preview is off, so the new tone is estimated, not announced,
#: and the runs go on until the bearing has moved to it
ESTIMATED = (('stiffness_controller', 'preview', False),)
ESTIMATED_END = 5.0
#: the damped hold's gains act in a fault: in both runs of those the link controller faults
FAULTED = (('link_controller', 'supervisor.max_tracking_error', 1e-4),)
#: the tracker's ``max_gap`` and the link controller's ``gains.bridge_limit`` act on gaps in
#: the stamps: in both runs 20 of every 100 states are lost (so the inputs have 20 ms gaps)
LOSSY = (('vts_sim_node', 'faults.drop_burst', (20, 100)),)     # (a tuple: a cache key)
OUTPUT = {'link_controller': '/vts/drive/command',
          'stiffness_controller': '/vts/bearing/command',
          'tone_estimator': '/vts/dominant_tone'}
SINE = {'components': [{'amplitude_deg': 5, 'frequency': 1.6}], 'ramp': 0.5}
NEXT = {'components': [{'amplitude_deg': 7, 'frequency': 2.0}]}     # the default ramp


class AB(GraphDriver):
    """One run of the graph; ``changes`` = ((node, parameter, value), ...) set at the pause."""

    def __init__(self, harness, changes=()):
        """Run to :data:`END` (:data:`ESTIMATED_END` with the preview off), keep the outputs."""
        self.end = ESTIMATED_END if ESTIMATED[0] in changes else END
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
        for node, name, value in changes:
            client = AsyncParameterClient(harness.probe_node, f'/vts/{node}')
            assert client.wait_for_services(timeout_sec=10.0)
            value = list(value) if isinstance(value, tuple) else value
            result = harness.result(client.set_parameters([Parameter(name, value=value)]))
            assert result.results[0].successful, result.results[0].reason
        assert self.send(NEXT).startswith('accepted')
        self.sim.set_parameters([Parameter('lockstep.pause_at', value=-1.0)])
        self.until(self.end)

    def output(self, node, before):
        """Return (stamp ms, values; NaN as None) of ``node``'s output before/after the pause."""
        return [(stamp_ms(m), tuple(None if v != v else v for v in (*m.position, *m.effort)))
                for m in self.outputs[node].messages
                if (stamp_ms(m) < PAUSE * 1000) == before and stamp_ms(m) <= self.end * 1000 - 100]


@pytest.fixture(scope='module')
def reference():
    """Return the outputs of the run without the change (for a base of changes), once each."""
    cache = {}

    def outputs(base):
        if base not in cache:
            with RosHarness() as harness:
                run = AB(harness, base)
                cache[base] = {node: (run.output(node, True), run.output(node, False))
                               for node in OUTPUT}
        return cache[base]
    return outputs


CASES = [
    ('link_controller', 'gains.link_bandwidth', 3.0),
    ('link_controller', 'gains.link_damping', 0.5),
    ('link_controller', 'gains.drive_bandwidth', 12.0),
    ('link_controller', 'gains.drive_damping', 0.5),
    ('link_controller', 'gains.link_friction_smoothing', 3.0),
    ('link_controller', 'gains.drive_friction_smoothing', 1.0),
    ('link_controller', 'gains.torque_limit', 20.0),
    ('link_controller', 'gains.velocity_filter', 2.0),
    ('link_controller', 'gains.sample_period', 0.002),
    ('link_controller', 'gains.gap_limit', 0.0005),
    ('link_controller', 'gains.delay_margin', 3.0),
    ('link_controller', 'gains.observer_torque_noise', 2.0),
    ('link_controller', 'gains.observer_disturbance_rate', 500.0),
    ('link_controller', 'gains.link_resolution', 0.01),
    ('link_controller', 'gains.drive_resolution', 0.01),
    ('link_controller', 'gains.harmonic_rate', 10.0),
    ('link_controller', 'gains.harmonic_limit', 0.01),
    ('link_controller', 'gains.harmonic_freeze', 0.0),
    ('link_controller', 'gains.friction_hold', 0.0),
    ('link_controller', 'gains.hold_speed', 1.0),
    ('link_controller', 'gains.mode', 'classic'),
    ('link_controller', 'supervisor.max_tracking_error', 1e-4),
    ('link_controller', 'supervisor.max_link_angle', 0.1),
    ('link_controller', 'supervisor.max_link_velocity', 0.5),
    ('link_controller', 'ramp', 0.2),
    ('stiffness_controller', 'enabled', False),
    ('stiffness_controller', 'preview', False),
    ('stiffness_controller', 'pid.kp', 2000.0),
    ('stiffness_controller', 'pid.ki', 0.0),
    ('stiffness_controller', 'pid.kd', 100.0),
    ('stiffness_controller', 'pid.output_limit', 20.0),
    ('stiffness_controller', 'pid.rate_limit', 0.01),
    ('stiffness_controller', 'pid.derivative_filter', 1.0),
    ('stiffness_controller', 'pid.acceleration_limit', 0.5),
    ('stiffness_controller', 'pid.mass', 0.0),
    ('stiffness_controller', 'pid.viscous', 0.0),
    ('stiffness_controller', 'pid.coulomb', 0.0),
    ('stiffness_controller', 'pid.velocity_feed_forward', False),
    ('stiffness_controller', 'pid.push_feed_forward', 0.0),
    ('stiffness_controller', 'schedule.settle_time', 2.0),
    ('stiffness_controller', 'schedule.advance', 0.5),
    ('stiffness_controller', 'supervisor.max_bearing_error', 1e-4),
    ('stiffness_controller', 'supervisor.max_bearing_velocity', 0.001),
    ('tone_estimator', 'tracker.rate', 100.0),
    ('tone_estimator', 'tracker.long_window', 1.0),
    ('tone_estimator', 'tracker.periods', 6.0),
    ('tone_estimator', 'tracker.min_window', 2.0),
    ('tone_estimator', 'tracker.resolution', 3.0),
    ('tone_estimator', 'tracker.update_period', 0.1),
    ('tone_estimator', 'tracker.min_frequency', 1.8),
    ('tone_estimator', 'tracker.max_frequency', 1.7),
    ('tone_estimator', 'tracker.hysteresis', 5.0),
    ('tone_estimator', 'tracker.max_tones', 1.0),
    ('tone_estimator', 'tracker.prune', 0.5),
    ('tone_estimator', 'tracker.detection', 0.5),
    ('tone_estimator', 'tracker.blend_ramp', 0.05),
    ('tone_estimator', 'tracker.min_ramp', 1.5),
    ('tone_estimator', 'tracker.max_ramp', 0.05),
    ('tone_estimator', 'tracker.lock_time', 0.05),
    ('link_controller', 'gains.fault_link_damping', 1.0, FAULTED),
    ('link_controller', 'gains.fault_drive_bandwidth', 20.0, FAULTED),
    ('link_controller', 'gains.fault_torque_limit', 1.0, FAULTED),
    ('tone_estimator', 'tracker.max_gap', 0.01, LOSSY),
    ('link_controller', 'gains.bridge_limit', 0.0001, LOSSY),
    ('stiffness_controller', 'move.horizon', 0.0, ESTIMATED),
    ('stiffness_controller', 'move.significance', 100.0, ESTIMATED),
    ('stiffness_controller', 'schedule.min_confidence', 1.0, ESTIMATED),
]


@pytest.mark.parametrize('case', CASES, ids=[c[1] for c in CASES])
def test_a_live_parameter_set_at_run_time_changes_the_behaviour(ros, reference, case):
    node, name, value, base = case if len(case) == 4 else case + ((),)
    run = AB(ros, base + ((node, name, value),))
    before, after = run.output(node, True), run.output(node, False)
    assert before and after
    assert before == reference(base)[node][0], 'lock-step did not repeat before the change'
    assert after != reference(base)[node][1], f'{name} = {value!r} changed nothing'
