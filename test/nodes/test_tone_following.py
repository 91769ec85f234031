"""
Stiffness that follows a changing motion (issue 13), through the full graph in lock-step.

Judged from the true bearing position (K_s = G I_t / q_s) and ``stiffness/state``: after a
frequency step the stiffness is within 2 % of the new antiresonance two periods after the
command has blended in (the tracker follows the blend itself), never outside the span of the
old and new values +- 2 %; with the link controller's preview the bearing arrives when the
new motion takes over; a chirp is followed within 3 %; a dual sine moves the bearing once;
a bad preview is refused and the target holds.
"""

import math

import numpy as np
import pytest
from rclpy.parameter import Parameter
from ros_harness import GraphDriver, stamp_ms
from sensor_msgs.msg import JointState
from std_msgs.msg import String
from trajectory_msgs.msg import JointTrajectory, JointTrajectoryPoint

from vts_control.nodes.link_controller import LinkControllerNode
from vts_control.nodes.stiffness_controller import StiffnessControllerNode
from vts_control.nodes.tone_estimator import ToneEstimatorNode
from vts_sim_node.node import VtsSimNode


def antiresonance(frequency):
    """K_s of eq. (2) at ``frequency`` Hz (Table 1)."""
    return 0.94 * (2.0 * math.pi * frequency) ** 2 - 6.81 * 9.81 * 0.362


class Following(GraphDriver):
    """The node set, tuned to ``frequency`` and tracking 7 deg there, adaptation on."""

    def __init__(self, harness, frequency, initial=None, **stiffness):
        """Start at ``initial`` K_s (default the antiresonance of ``frequency``); run 4 s."""
        self.harness = harness
        initial = initial or antiresonance(frequency)
        harness.add(VtsSimNode, **{'initial.bearing_position': 15.0 / initial})
        harness.add(LinkControllerNode)
        harness.add(ToneEstimatorNode)
        self.stiffness = harness.add(StiffnessControllerNode, **{'enabled': True, **stiffness})
        self.state = harness.probe(JointState, '/vts/stiffness/state')
        self.attach(harness)
        assert self.send(sine(frequency)).startswith('accepted')
        self.until(4.0)

    def series(self, start, end=math.inf):
        """Return (t, K_s) of the true bearing position in [start, end)."""
        rows = [(stamp_ms(m) / 1e3, 15.0 / m.position[2]) for m in self.truth.messages
                if start * 1e3 <= stamp_ms(m) < end * 1e3]
        return tuple(np.array(column) for column in zip(*rows))

    def settled(self, target, start, tolerance=0.02):
        """Return the time after which K_s stays within ``tolerance`` of ``target``."""
        t, k = self.series(start)
        outside = t[np.abs(k / target - 1.0) > tolerance]
        return float(outside[-1]) if outside.size else start


def sine(frequency, start=None):
    document = {'components': [{'amplitude_deg': 7, 'frequency': frequency}], 'ramp': 1.0}
    if start is not None:
        document['start'] = start
    return document


STEPS = [(2.0, 1.4), (1.6, 2.0), (1.4, 2.5)]


@pytest.mark.parametrize('old, new', STEPS, ids=[f'{a}-{b}Hz' for a, b in STEPS])
def test_a_frequency_step_without_preview_is_followed_within_two_periods(ros, old, new):
    rig = Following(ros, old, preview=False)
    tones = ros.probe(JointState, '/vts/dominant_tone')
    start = 6.0                  # sent 1 s ahead with its start time, the default 1 s blend
    rig.until(start - 1.0)
    assert rig.send(sine(new, start)).startswith('accepted')
    rig.until(start + 1.0 + 6.0 / new)
    # the coming tone's takeover is never announced as past (its consumer refused it, and
    # lock-step waited on wall time for an estimate that did not come)
    coming = [m.position[9] for m in tones.messages if math.isfinite(m.position[9])]
    assert not coming or min(coming) >= 0.0     # measured: 3e-10 and 4e-8 s at the least
    assert '/vts/dominant_tone' not in rig.stiffness.guard.rejected
    k_old, k_new = antiresonance(old), antiresonance(new)
    blended = start + 1.0
    assert rig.settled(k_new, start - 1.0) <= blended + 2.0 / new
    _, k = rig.series(start - 1.0)
    assert np.min(k) >= 0.98 * min(k_old, k_new) and np.max(k) <= 1.02 * max(k_old, k_new)


@pytest.mark.parametrize('advance, within', [(0.0, 0.5), (0.2, 0.3)], ids=['arrive', 'early'])
def test_with_the_preview_the_bearing_arrives_with_the_new_motion(ros, advance, within):
    # with the default the bearing arrives when the new tone takes over (mid-blend, the least
    # energy); schedule.advance = 0.2 s meets "0.3 s after the new motion starts"
    rig = Following(ros, 2.0, **{'schedule.advance': advance})
    status = ros.probe(String, '/vts/stiffness_controller/status')
    start = 6.0
    rig.until(start - 1.0)
    assert rig.send(sine(1.4, start)).startswith('accepted')
    rig.until(start + 3.0)
    # each move is said once, not again each time an estimate plans it anew (10 a second)
    said = [m.data for m in status.messages if m.data.startswith('stiffness: ')]
    assert 1 <= len(said) <= 4 and all(a != b for a, b in zip(said, said[1:])), said
    assert rig.settled(antiresonance(1.4), start - 1.0) <= start + within
    _, k = rig.series(start - 1.0)
    assert np.min(k) >= 0.98 * antiresonance(1.4) and np.max(k) <= 1.02 * antiresonance(2.0)


@pytest.mark.parametrize('preview', [False, True], ids=['tracked', 'previewed'])
def test_a_chirp_is_followed_within_3_percent(ros, preview):
    f0, f1, sweep, lead = 1.3, 2.5, 30.0, 2.0
    rig = Following(ros, f0, preview=preview)
    refusals = ros.probe(String, '/vts/stiffness_controller/status')
    rig.until(5.0)
    start, rate = 6.0, 100.0
    t = np.arange(int((lead + sweep + 1.0) * rate) + 1) / rate
    beta = (f1 - f0) / sweep
    instantaneous = f0 + beta * np.clip(t - lead, 0.0, sweep)        # Hz
    phase = 2.0 * math.pi * np.concatenate([[0.0], np.cumsum(instantaneous[:-1]) / rate])
    # a sampled trajectory: the running sine blends into it at its start, 7 deg throughout
    q = math.radians(7.0) * np.sin(phase)
    message = JointTrajectory(joint_names=['link'])
    message.header.stamp.sec = int(start)
    for time, position in zip(t, q):
        point = JointTrajectoryPoint(positions=[float(position)])
        point.time_from_start.sec = int(time)
        point.time_from_start.nanosec = int(round((time % 1.0) * 1e9)) % 1_000_000_000
        message.points.append(point)
    publisher = ros.probe_node.create_publisher(JointTrajectory, '/vts/trajectory', 10)
    count = len(rig.status.messages)
    publisher.publish(message)
    assert rig.answer(count, timeout=30.0).startswith('accepted')
    end = start + lead + sweep
    rig.until(end)
    # to the sweep's end, the preview's too (it follows a sweep into the held tone)
    times, k = rig.series(start + lead + 2.0, end)
    frequency = f0 + beta * (times - start - lead)
    error = np.max(np.abs(k / antiresonance(frequency) - 1.0))
    print(f'chirp {f0} -> {f1} Hz (preview {preview}): stiffness within {100 * error:.2f} % '
          f'of the antiresonance')
    assert error <= 0.03
    # every 50 Hz plan of the sweep was taken (one refused for its spacing was a real bug)
    assert not [m.data for m in refusals.messages if 'link_plan' in m.data]


def test_the_figure_10_dual_sine_moves_the_bearing_once(ros):
    rig = Following(ros, 1.6, initial=56.3, enabled=False)
    dual = {'components': [{'amplitude_deg': 5, 'frequency': 1.6},
                           {'amplitude_deg': 2.5, 'frequency': 0.8}], 'ramp': 1.0}
    assert rig.send(dual).startswith('accepted')
    rig.until(8.0)
    rig.stiffness.set_parameters([Parameter('enabled', value=True)])
    rig.until(14.0)
    targets = [m.position[0] for m in rig.state.messages if stamp_ms(m) >= 8000]
    changes = sum(abs(b / a - 1.0) > 1e-3 for a, b in zip(targets, targets[1:]))
    assert changes <= 1
    assert rig.settled(antiresonance(1.6), 9.0) <= 10.0


def test_a_bad_preview_is_refused_and_the_target_holds(ros):
    rig = Following(ros, 1.6)
    status = ros.probe(String, '/vts/stiffness_controller/status')
    plan = ros.probe_node.create_publisher(JointState, '/vts/link_plan/tones', 10)
    bad = JointState(name=['tone_0', 'ramp', 'duration'], position=[math.nan, 1.0, math.inf],
                     velocity=[0.1, 0.0, 0.0], effort=[0.0, 0.0, 0.0])
    bad.header.stamp.sec = 5
    assert ros.wait_until(lambda: plan.get_subscription_count() > 0)
    plan.publish(bad)
    absurd = JointState(name=['tone_0', 'ramp', 'duration'], position=[500.0, 1.0, math.inf],
                        velocity=[0.1, 0.0, 0.0], effort=[0.0, 0.0, 0.0])
    absurd.header.stamp.sec = 5
    plan.publish(absurd)
    assert status.wait_for(lambda m: sum('link_plan/tones' in s.data for s in m) >= 2)
    texts = [s.data for s in status.messages if 'link_plan/tones' in s.data]
    assert 'nan' in texts[0] and 'must be finite' in texts[0]
    assert '500' in texts[1] and '20' in texts[1]
    rig.until(7.0)
    assert rig.settled(antiresonance(1.6), 4.0) <= 4.0


def test_a_takeover_announced_at_its_moment_is_published_as_due_now_and_taken(ros):
    from vts_control.core.tone_estimation import Tone, ToneEstimate
    from vts_control.core.tone_message import check_tone
    estimator = ros.add(ToneEstimatorNode)
    tones = ros.probe(JointState, '/vts/dominant_tone')
    assert ros.wait_for_graph(lambda: estimator.tone_pub.get_subscription_count() > 0)
    stamp_ns = 5_000_000_000
    estimate = ToneEstimate(Tone(2.0, 0.1, 0.0, 1.0), 0.9, 'following a blend',
                            next_tone=Tone(1.4, 0.1, 0.0, 1.0), next_time=5.0 - 1e-9)
    estimator.publish(estimate, stamp_ns)
    assert tones.wait_count(1)
    msg = tones.messages[-1]
    assert msg.position[9] == 0.0
    taken = check_tone(msg.name, msg.position, 5.0)
    assert taken.next_tone.frequency == 1.4 and taken.next_time == 5.0


@pytest.mark.parametrize('origin_s', [0.0, 1.8e9], ids=['lock-step', 'wall-clock'])
def test_a_coming_tone_is_announced_on_wall_clock_stamps_as_on_lock_step_ones(ros, origin_s):
    # the tracker took stamp_ns * 1e-9: at 1.8e9 s a float is 0.24 us coarse, the blend fit
    # was no longer exact, and the announcement of 1.4 Hz before the takeover did not come
    from types import SimpleNamespace
    from vts_control.core.reference_generator import ReferenceGenerator
    from vts_control.core.trajectory_commands import parse_multisine
    estimator = ros.add(ToneEstimatorNode)
    tones = ros.probe(JointState, '/vts/dominant_tone')
    assert ros.wait_for_graph(lambda: estimator.tone_pub.get_subscription_count() > 0)
    generator = ReferenceGenerator()
    generator.start((0.0,) * 5, 0.0)
    generator.apply(parse_multisine('components: [{amplitude_deg: 7, frequency: 2.0}]'), 0.0)
    origin_ns = int(origin_s * 1e9)
    for k in range(2200):                      # 11 s at 200 Hz, as link_reference comes
        t = k * 0.005
        if k == 1200:
            generator.apply(parse_multisine('components: [{amplitude_deg: 7, frequency: 1.4}]'
                                            '\nramp: 1.0'), t)
        estimator.on_reference(SimpleNamespace(name=['link'], stamp_ns=origin_ns + k * 5_000_000,
                                               position=[generator.derivatives(t)[0]]))
        if k % 10 == 0:
            ros.spin_for(0.001)
    assert tones.wait_count(200, timeout=10.0)
    coming = [m.position[7] for m in tones.messages if math.isfinite(m.position[9])]
    assert coming and all(abs(f / 1.4 - 1.0) <= 0.005 for f in coming), coming
