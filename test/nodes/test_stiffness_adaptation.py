"""Online stiffness adaptation in lock-step with the full graph (paper Figures 6, 9, 10)."""

import math

import numpy as np
import pytest
from ros_harness import GraphDriver, stamp_ms
from sensor_msgs.msg import JointState
from std_msgs.msg import String
from std_srvs.srv import SetBool

from vts_control.nodes.link_controller import LinkControllerNode
from vts_control.nodes.stiffness_controller import StiffnessControllerNode
from vts_control.nodes.tone_estimator import ToneEstimatorNode
from vts_sim_node.node import VtsSimNode

K_TARGET = 70.817   # eq. (2) at 1.6 Hz


stamp = stamp_ms


class FullGraph(GraphDriver):
    """Sim, link controller, tone estimator and stiffness controller, all in lock-step."""

    def __init__(self, harness, stiffness=56.3, **sim_parameters):
        """Start detuned at ``stiffness`` (bearing at G I_t / K_s)."""
        self.harness = harness
        self.sim = harness.add(VtsSimNode, **{'initial.bearing_position': 15.0 / stiffness,
                                              **sim_parameters})
        harness.add(LinkControllerNode)
        harness.add(ToneEstimatorNode)
        self.stiffness = harness.add(StiffnessControllerNode)
        self.state = harness.probe(JointState, '/vts/stiffness/state')
        self.tone = harness.probe(JointState, '/vts/dominant_tone')
        self.said = harness.probe(String, '/vts/stiffness_controller/status')
        self.enable_client = harness.probe_node.create_client(
            SetBool, '/vts/stiffness_controller/enable')
        self.attach(harness)

    def send(self, document):
        """Send a multisine document and check it was accepted."""
        answer = super().send(document)
        assert answer.startswith('accepted'), answer

    def enable(self, on=True):
        """Call the enable service; return the sim time (s) at which it took effect."""
        assert self.enable_client.wait_for_service(timeout_sec=10.0)
        future = self.enable_client.call_async(SetBool.Request(data=on))
        assert self.harness.wait_until(future.done, timeout=10.0)
        return stamp(self.truth.messages[-1]) / 1000.0

    def stiffness_series(self):
        """(time s, stiffness N*m/rad) from the ground truth bearing position."""
        return np.array([(stamp(m) / 1000.0, 15.0 / m.position[2]) for m in self.truth.messages])

    def energy_per_oscillation(self, start, end, period=0.625):
        """Mean true mechanical drive energy per period (abs convention) in [start, end)."""
        power = np.array([m.position[5] for m in self.truth.messages
                          if start * 1000 <= stamp(m) < end * 1000])
        periods = int(len(power) * 1e-3 / period)
        return float(np.sum(np.abs(power[:int(periods * period * 1000)])) * 1e-3 / periods), \
            float(np.max(np.abs(power)))


def test_figure_6_9_adaptation_from_detuned_start(ros):
    graph = FullGraph(ros)
    graph.send({'components': [{'amplitude_deg': 5, 'frequency': 1.6}], 'ramp': 1.0})
    graph.until(6.0)
    tone = dict(zip(graph.tone.messages[-1].name, graph.tone.messages[-1].position))
    assert tone['frequency'] == pytest.approx(1.6, rel=0.01)
    before, before_peak = graph.energy_per_oscillation(3.5, 6.0)
    enabled_at = graph.enable()
    graph.until(enabled_at + 4.0)
    series = graph.stiffness_series()
    after_enable = series[series[:, 0] >= enabled_at]
    outside = after_enable[np.abs(after_enable[:, 1] / K_TARGET - 1.0) > 0.02]
    settle = (outside[-1, 0] - enabled_at) if len(outside) else 0.0
    after, after_peak = graph.energy_per_oscillation(enabled_at + 1.5, enabled_at + 4.0)
    print(f'settled in {settle:.3f} s; energy per oscillation {before:.3f} J -> {after:.4f} J; '
          f'power amplitude {before_peak:.2f} W -> {after_peak:.2f} W')
    assert settle <= 0.625
    assert after <= 0.08
    assert after <= 0.2 * before


def test_adaptation_with_commands_ten_periods_late_keeps_the_bearing_within_its_limits(ros):
    # a controller answering late (real time beside a CPU hog: up to 13 ms) must not make
    # the bearing overshoot its setpoint profile's 0.4 m/s into the supervisor's 0.6 m/s:
    # with the profile's former 10 m/s^2 this move peaked at 0.61 m/s and the bearing faulted
    graph = FullGraph(ros, **{'lockstep.command_delay': 0.010})
    graph.send({'components': [{'amplitude_deg': 5, 'frequency': 1.6}], 'ramp': 1.0})
    graph.until(6.0)
    enabled_at = graph.enable()
    graph.until(enabled_at + 3.0)
    names = graph.state.messages[-1].name
    assert max(m.position[names.index('fault')] for m in graph.state.messages) == 0.0
    speed = max(abs(m.velocity[2]) for m in graph.truth.messages)
    print(f'bearing peak speed {speed:.3f} m/s with commands acting 10 ms late')
    assert speed <= 0.5
    assert 15.0 / graph.truth.messages[-1].position[2] == pytest.approx(K_TARGET, rel=0.02)


def _amplitude_at(signal, frequency, rate=1000.0):
    t = np.arange(len(signal)) / rate
    basis = np.column_stack([np.ones_like(t), np.cos(2 * math.pi * frequency * t),
                             np.sin(2 * math.pi * frequency * t)])
    coefficients = np.linalg.lstsq(basis, signal - np.mean(signal), rcond=None)[0]
    return float(np.hypot(coefficients[1], coefficients[2]))


def test_figure_10_dual_sine_selects_1_6_hz_and_the_drive_moves_at_0_8_hz(ros):
    graph = FullGraph(ros)
    graph.send({'components': [{'amplitude_deg': 10, 'frequency': 1.6},
                               {'amplitude_deg': 5, 'frequency': 0.8}], 'ramp': 1.0})
    graph.until(6.0)
    enabled_at = graph.enable()
    graph.until(enabled_at + 5.0)
    tone = dict(zip(graph.tone.messages[-1].name, graph.tone.messages[-1].position))
    assert tone['frequency'] == pytest.approx(1.6, rel=0.01)
    assert 15.0 / graph.truth.messages[-1].position[2] == pytest.approx(K_TARGET, rel=0.02)
    window = [m for m in graph.truth.messages if stamp(m) >= (enabled_at + 2.5) * 1000]
    link = np.array([m.position[0] for m in window])
    drive = np.array([m.position[1] for m in window])
    # the 1.6 Hz component is removed from the drive motion, the 0.8 Hz one passes
    assert _amplitude_at(drive, 1.6) <= 0.1 * _amplitude_at(link, 1.6)
    assert _amplitude_at(drive, 0.8) >= 0.5 * _amplitude_at(link, 0.8)
    # each kind of decision is said once per move, not once per estimate (20 a second; the
    # dual sine's estimates differ in the 13th digit, and each line was logged)
    estimates = sum(stamp(m) >= enabled_at * 1000 for m in graph.tone.messages)
    decisions = [m.data for m in graph.said.messages if m.data.startswith('stiffness: ')]
    assert estimates >= 80 and 1 <= len(decisions) <= 4, (estimates, decisions)


def test_frequency_step_1_6_to_2_0_hz_latency_and_settling(ros):
    graph = FullGraph(ros)
    graph.send({'components': [{'amplitude_deg': 5, 'frequency': 1.6}], 'ramp': 1.0})
    graph.until(6.0)
    graph.enable()
    graph.until(8.0)
    step_at = stamp(graph.truth.messages[-1]) / 1000.0
    graph.send({'components': [{'amplitude_deg': 5, 'frequency': 2.0}], 'ramp': 0.5})
    graph.until(step_at + 6.0)
    tones = [(stamp(m) / 1000.0, dict(zip(m.name, m.position))['frequency'])
             for m in graph.tone.messages if stamp(m) >= step_at * 1000]
    # latency: from the step until the estimate stays within 1 % of 2.0 Hz (K_s ~ f^2, so
    # that is the 2 % band of the stiffness)
    latency = max(t for t, f in tones if not abs(f / 2.0 - 1.0) <= 0.01) - step_at
    k_target = 0.94 * (2 * math.pi * 2.0) ** 2 - 6.81 * 9.81 * 0.362
    series = graph.stiffness_series()
    after = series[series[:, 0] >= step_at]
    outside = after[np.abs(after[:, 1] / k_target - 1.0) > 0.02]
    settling = outside[-1, 0] - step_at
    print(f'frequency step 1.6 -> 2.0 Hz: estimator stays within 1 % after {latency:.2f} s, '
          f'stiffness within 2 % of {k_target:.1f} N*m/rad after {settling:.2f} s')
    # the 4 s window (plus the 0.5 s blend) refills with the new tone; the bearing follows
    assert latency <= 4.5 + 0.1
    assert settling <= latency + 0.625


@pytest.mark.parametrize('second', [(5, 0.8), (5, 2.4), (10, 0.8), (10, 2.4)])
def test_figure_7_antiresonance_held_at_1_6_hz(ros, second):
    amplitude, frequency = second
    graph = FullGraph(ros, stiffness=K_TARGET)      # adaptation off: the bearing holds
    graph.send({'components': [{'amplitude_deg': 10, 'frequency': 1.6},
                               {'amplitude_deg': amplitude, 'frequency': frequency}],
                'ramp': 1.0})
    graph.until(6.3)
    window = [m for m in graph.truth.messages if 1250 <= stamp(m) < 6250]   # whole periods
    link = np.array([m.position[0] for m in window])
    drive = np.array([m.position[1] for m in window])
    assert _amplitude_at(drive, 1.6) <= 0.1 * _amplitude_at(link, 1.6)
    # the other tone passes through to the drive (eq. (5): about 1x at 0.8 Hz, 1.7x at 2.4)
    assert _amplitude_at(drive, frequency) >= 0.3 * _amplitude_at(link, frequency)
