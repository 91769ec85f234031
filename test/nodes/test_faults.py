"""
Faults in lock-step (deterministic): stalls, lost states, a NaN, a rogue, limits crossed.

The full graph tracks 5 deg at 1.6 Hz at antiresonance with adaptation on; at 5 s a fault is
injected (the simulator's ``faults.*``, a rogue publisher, or a limit lowered under the
motion). Judged from the ground truth: the drive torque stays near its steady peak, the link
within +-65 deg, and the trajectory resumes; a limit crossing faults within 20 ms and the
damped hold brings the link to rest until ``~/reset`` and a new command.
"""

import math

import numpy as np
import pytest
from rclpy.parameter import Parameter
from rigs import FaultRig, FROM_REST, inject, SINE
from ros_harness import GraphDriver, RosHarness, stamp_ms
from sensor_msgs.msg import JointState

from vts_control.nodes.link_controller import LinkControllerNode
from vts_control.nodes.stiffness_controller import StiffnessControllerNode
from vts_sim_node.node import VtsSimNode

COULOMB = 2.4          # N*m: the drive's Coulomb friction, paid again whenever it must move


@pytest.fixture
def rig(ros):
    return FaultRig(ros)


def judge(rig, peak, ratio, resumed_by, end=9.0):
    """Run to ``end``; check torque, excursion, that nothing faulted and the sine resumed."""
    rig.until(end)
    _, link, torque = rig.series(4.9, end)
    assert np.max(np.abs(torque)) <= ratio * peak, (np.max(np.abs(torque)), peak)
    assert np.max(np.abs(link)) <= math.radians(65.0)
    assert rig.link.supervisor.mode == 'run', rig.link.supervisor.reason
    assert rig.tracking_error_deg(resumed_by, end) <= 0.05
    return float(np.max(np.abs(torque)) / peak)


def blend_from_rest(harness, **faults):
    """Blend FROM_REST in at 1 s from rest (K_s 56.3), run to 4.5 s; return the nodes and truth."""
    sim = harness.add(VtsSimNode, **{'initial.bearing_position': 15.0 / 56.3,
                                     'lockstep.pause_at': 1.0},
                      **{f'faults.{name}': value for name, value in faults.items()})
    link = harness.add(LinkControllerNode)
    harness.add(StiffnessControllerNode)             # adaptation off: holds the bearing
    driver = GraphDriver()
    driver.attach(harness)
    driver.until(1.0)
    assert harness.wait_until(lambda: sim.step == 1000)
    assert driver.send(FROM_REST).startswith('accepted')
    sim.set_parameters([Parameter('lockstep.pause_at', value=-1.0)])
    driver.until(4.5)
    return sim, link, driver.truth_series(1.0, 4.5)


@pytest.fixture(scope='module')
def undisturbed_blend():
    with RosHarness() as harness:
        yield blend_from_rest(harness)[2]


def test_states_lost_early_in_a_blend_from_rest_leave_the_link_on_it(ros, undisturbed_blend):
    # traced in real time beside a CPU hog: 15 states lost 76 ms into the blend from rest,
    # and the re-entry's stop of the measured motion ran the link to the 62 deg limit
    sim, link, (_, angle, torque) = blend_from_rest(ros, drop_windows=[1.076, 1.091])
    assert sim.counts['dropped_states'] == 15 and link.counts['reentries'] >= 2
    assert link.supervisor.mode == 'run', link.supervisor.reason
    _, base_angle, base_torque = undisturbed_blend
    assert np.max(np.abs(angle)) <= np.max(np.abs(base_angle)) + math.radians(0.1)
    assert np.max(np.abs(torque)) <= 1.05 * np.max(np.abs(base_torque))


def test_a_burst_of_50_lost_states_is_bridged(rig):
    peak = rig.steady_peak()
    inject(rig, drop_windows=[5.0, 5.05])
    judge(rig, peak, 1.2, resumed_by=7.1)        # after the 2 s re-entry blend
    assert rig.sim.counts['dropped_states'] == 50


def test_a_nan_state_is_refused_and_changes_nothing(rig):
    peak = rig.steady_peak()
    inject(rig, nan_at=[5.0])
    judge(rig, peak, 1.2, resumed_by=5.1)
    assert any('not finite' in m.data for m in rig.link_status.messages)


def test_five_of_every_hundred_states_lost(rig):
    peak = rig.steady_peak()
    inject(rig, drop_burst=[5, 100])
    judge(rig, peak, 1.2, resumed_by=6.0)


def test_a_stiffness_controller_stall_of_half_a_second(rig):
    # its commands stop reaching the bearing for 0.5 s (the bearing's watchdog zeroes them)
    peak = rig.steady_peak()
    inject(rig, ignore_windows=[5.0, 5.5], ignore_axes=['bearing'])
    judge(rig, peak, 1.2, resumed_by=5.1)


def test_a_stall_of_half_a_second_re_enters_and_resumes_the_sine(rig):
    # a stalled simulator, or a stalled link controller, as the loop sees either: no states
    # and no commands for 0.5 s; the drive's watchdog zeroes its current after 50 ms
    peak = rig.steady_peak()
    inject(rig, drop_windows=[5.0, 5.5])
    ratio = judge(rig, peak, 1.0 + (1.05 * COULOMB) / peak, resumed_by=8.0)
    # at antiresonance the steady torque is only the spring's: re-synchronising the link
    # moves the drive, which pays its Coulomb friction on top (measured ratio ~1.24)
    assert ratio > 1.0 and rig.link.counts['reentries'] >= 1


def test_a_tone_estimator_stall_leaves_the_stiffness_where_it_is(rig):
    stiffness = rig.sim.actuator.plant.stiffness()
    rig.harness.executor.remove_node(rig.estimator)
    rig.until(5.5)
    rig.harness.executor.add_node(rig.estimator)
    peak = rig.steady_peak()
    judge(rig, peak, 1.2, resumed_by=5.0)
    assert abs(rig.sim.actuator.plant.stiffness() / stiffness - 1.0) < 0.01


def test_a_rogue_state_publisher_is_refused_and_reported(rig):
    from diagnostic_msgs.msg import DiagnosticArray
    diagnostics = rig.harness.probe(DiagnosticArray, '/diagnostics')
    rogue = rig.harness.probe_node.create_publisher(JointState, '/vts/joint_states', 100)
    peak = rig.steady_peak()
    start = len(rig.truth.messages)

    spoofing = [True]

    def spoof(msg):           # every true state answered by a rogue one: wrong, but plausible
        if not spoofing:
            return
        fake = JointState(header=msg.header, name=['link', 'drive', 'bearing'],
                          position=[0.3, 0.3, msg.position[2]], velocity=[0.0, 0.0, 0.0],
                          effort=[math.nan, 0.0, 0.0])
        fake.header.stamp.nanosec = (fake.header.stamp.nanosec + 500_000) % 1_000_000_000
        rogue.publish(fake)
    rig.harness.probe_node.create_subscription(JointState, '/vts/ground_truth', spoof, 100)
    judge(rig, peak, 1.2, resumed_by=5.0, end=7.0)
    assert len(rig.truth.messages) - start > 1500
    assert rig.link.source.refused > 1000
    assert diagnostics.wait_for(lambda m: any(
        'second publisher on joint_states' in s.message for d in m for s in d.status))
    assert any(m.data.startswith('more than one publisher on joint_states: /test_probe')
               for m in rig.link_status.messages)
    spoofing.clear()                        # the rogue leaves: said, and the WARN ends
    rig.harness.probe_node.destroy_publisher(rogue)
    assert rig.harness.wait_for_graph(lambda: any(
        m.data == 'one publisher on joint_states again' for m in rig.link_status.messages))
    assert rig.link.level()[0] == 'OK'


def test_a_bearing_run_away_brakes_in_the_fault_answer_and_a_reset_drops_its_target(rig):
    commands = rig.harness.probe(JointState, '/vts/bearing/command')
    stiffness = rig.stiffness
    stiffness.set_parameters([Parameter('supervisor.max_bearing_velocity', value=0.05)])
    # the preview moves the bearing toward 2 Hz's antiresonance at up to 0.4 m/s: a fault
    assert rig.send({'components': [{'amplitude_deg': 5, 'frequency': 2.0}],
                     'ramp': 0.5}).startswith('accepted')
    assert rig.harness.wait_until(lambda: stiffness.fault_stamp is not None, timeout=60.0)
    stamp, target = stiffness.fault_stamp // 1_000_000, stiffness.scheduler.target
    assert 'velocity' in stiffness.fault and target is not None
    assert commands.wait_for(lambda m: m and stamp_ms(m[-1]) >= stamp)
    rig.until(stamp / 1e3 + 0.01)
    force = next(c.effort[0] for c in commands.messages if stamp_ms(c) == stamp)
    velocity = next(m.velocity[2] for m in rig.truth.messages if stamp_ms(m) == stamp)
    assert abs(velocity) > 0.05 and force * velocity <= 0.0     # never pushes it on
    # the limit back and a reset: the bearing holds where it is, not back toward the target
    stiffness.set_parameters([Parameter('supervisor.max_bearing_velocity', value=0.6)])
    rig.harness.executor.remove_node(rig.estimator)     # no new estimate to decide a move
    response = rig.reset(node='stiffness_controller')
    assert response.success and 'holding the measured position' in response.message
    reset_at, held = rig.truth.messages[-1], rig.truth.messages[-1].position[2]
    rig.until(stamp_ms(reset_at) / 1e3 + 1.0)
    assert stiffness.scheduler.target is None and not stiffness.fault
    later = [m.position[2] for m in rig.truth.messages if stamp_ms(m) > stamp_ms(reset_at)]
    assert max(abs(q - held) for q in later) < 1e-3 < abs(target.bearing_position - held)


def test_a_limit_crossed_faults_within_20_ms_then_holds_until_reset(rig):
    limit = math.radians(4.0)
    rig.link.set_parameters([Parameter('supervisor.max_link_angle', value=limit)])
    rig.until(6.0)
    t, link, torque = rig.series(4.9, 6.0)
    crossed = t[np.argmax(np.abs(link) > limit)]
    assert rig.link.supervisor.mode == 'fault'
    assert 0.0 <= rig.link.supervisor.fault_time - crossed <= 0.020
    # commands are refused in the fault; the damped hold brings the link to rest
    assert 'in fault' in rig.send(SINE)
    rig.until(8.0)
    t, link, torque = rig.series(rig.link.supervisor.fault_time, 8.0)
    assert np.max(np.abs(torque)) <= rig.link.controller.gains.fault_torque_limit + 1e-9
    assert np.max(np.abs(link[t > 7.0])) < limit
    assert np.ptp(link[t > 7.5]) < math.radians(0.5)
    # reset (the limit back), a new command: tracking again
    rig.link.set_parameters([Parameter('supervisor.max_link_angle', value=math.radians(62))])
    assert rig.reset().success and rig.link.supervisor.mode == 'hold'
    assert rig.send(SINE).startswith('accepted')
    rig.until(11.0)
    assert rig.link.supervisor.mode == 'run'
    assert rig.tracking_error_deg(10.5, 11.0) <= 0.05
    # (a new command blends in from rest: a start, not a recovery; the drive stays unsaturated)
    assert np.max(np.abs(rig.series(8.0, 11.0)[2])) < rig.link.controller.gains.torque_limit
