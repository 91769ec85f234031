"""Link controller in lock-step with the simulated hardware (issue 4's acceptance runs)."""

import math

from hypothesis import given, HealthCheck, settings, strategies as st
import numpy as np
import pytest
from rigs import Rig
from sensor_msgs.msg import JointState
from std_msgs.msg import String

from vts_control.nodes.link_controller import LinkControllerNode


SINE = {'components': [{'amplitude_deg': 10, 'frequency': 1.6}], 'ramp': 1.0}
DUAL = {'components': [{'amplitude_deg': 10, 'frequency': 1.6},
                       {'amplitude_deg': 5, 'frequency': 0.8}], 'ramp': 1.0}
DUAL_2_4 = {'components': [{'amplitude_deg': 5, 'frequency': 1.6},
                           {'amplitude_deg': 5, 'frequency': 2.4}], 'ramp': 1.0}
MISMATCH = ({'plant.link_inertia': 0.94 * 1.1, 'plant.link_mass': 6.81 * 1.1,
             'plant.link_coulomb_friction': 0.033 * 1.1,
             'plant.drive_coulomb_friction': 2.4 * 1.1},
            {'plant.link_inertia': 0.94 * 0.9, 'plant.link_mass': 6.81 * 0.9,
             'plant.link_coulomb_friction': 0.033 * 0.9,
             'plant.drive_coulomb_friction': 2.4 * 0.9})


@pytest.mark.parametrize('document', [SINE, DUAL], ids=['sine', 'dual'])
def test_tracking_with_nominal_parameters(ros, document):
    rig = Rig(ros)
    assert rig.send(document).startswith('accepted')
    rig.until(5.5)
    error = rig.errors_deg(3.0, 5.5)
    assert len(error) >= 2.5 * 1000 / 5 - 1          # the reference goes out every 5th state
    assert np.sqrt(np.mean(error ** 2)) <= 0.05


@pytest.mark.parametrize('plant', MISMATCH, ids=['plus10', 'minus10'])
@pytest.mark.parametrize('document', [SINE, DUAL], ids=['sine', 'dual'])
def test_tracking_with_plus_minus_10_percent_model_error(ros, document, plant):
    rig = Rig(ros, plant=plant)
    assert rig.send(document).startswith('accepted')
    rig.until(5.5)
    error = rig.errors_deg(3.0, 5.5)
    assert np.sqrt(np.mean(error ** 2)) <= 0.2
    assert np.max(np.abs(error)) <= 0.5


def test_stiffness_ramp_56_to_71_while_tracking(ros):
    rig = Rig(ros, stiffness=56.0)
    rig.send(SINE)
    rig.until(3.5)
    steady = rig.errors_deg(2.5, 3.5)
    # move the bearing from 15/56 to 15/71 m within 0.5 s (the hold's PD follows the target)
    from rclpy.parameter import Parameter
    start_length, end_length = 15.0 / 56.0, 15.0 / 71.0
    for i in range(1, 51):
        target = start_length + (end_length - start_length) * i / 50
        rig.hold.set_parameters([Parameter('bearing.target', value=target)])
        rig.until(3.5 + 0.01 * i)
    rig.until(5.0)
    during = rig.errors_deg(3.5, 5.0)
    assert float(rig.sim.actuator.plant.stiffness()) == pytest.approx(71.0, rel=0.03)
    # within the nominal tracking bound (0.05 deg) throughout; steady tracking itself is
    # far below it (the harmonic feed-forward re-adapts to the new stiffness in seconds)
    assert np.sqrt(np.mean(steady ** 2)) <= 0.005
    assert np.sqrt(np.mean(during ** 2)) <= 0.05
    assert np.max(np.abs(during)) <= 0.05


def test_trajectory_switch_and_restart_have_no_torque_spike(ros):
    from rclpy.qos import DurabilityPolicy, QoSProfile
    rig = Rig(ros)
    echoes = ros.probe(String, '/vts/link_controller/accepted',
                       QoSProfile(depth=1, durability=DurabilityPolicy.TRANSIENT_LOCAL))
    rig.send(SINE)
    rig.until(3.0)
    single = np.max(np.abs(rig.torques(2.0, 3.0)))
    assert rig.send(DUAL).startswith('accepted')
    rig.until(7.0)
    # the switch blends: no torque above the larger of the two steady peaks (+ 20 %)
    dual = np.max(np.abs(rig.torques(4.5, 7.0)))
    assert np.max(np.abs(rig.torques(3.0, 4.5))) <= 1.2 * max(single, dual)
    # restart the controller mid-run: a new instance takes over from the measured state and,
    # given the trajectory its predecessor had accepted (as vts up does), resumes it
    assert echoes.wait_count(2)
    ros.remove(rig.link)
    rig.link = ros.add(LinkControllerNode)
    assert rig.send(echoes.messages[-1].data).startswith('accepted')
    rig.until(10.0)
    assert np.max(np.abs(rig.torques(7.0, 10.0))) <= 1.2 * dual
    assert np.max(np.abs(rig.errors_deg(9.5, 10.0))) <= 0.05       # the dual sine again


def test_a_controller_restarted_with_its_command_rejoins_it(ros, tmp_path):
    # as vts up restarts one: the new process is handed the echo of the last accepted
    # command (resume_file), so it has it at its first state and rejoins it (1.005x the
    # steady peak, 0.017 deg). Continuing one fitted tone of this dual sine (1.6 + 2.4 Hz), as
    # a restart did, went 0.74 deg off the trajectory here and to 1.5-2.2x the peak offline
    from rclpy.qos import DurabilityPolicy, QoSProfile
    from vts_control.nodes.resume import write_resume
    rig = Rig(ros)
    echoes = ros.probe(String, '/vts/link_controller/accepted',
                       QoSProfile(depth=1, durability=DurabilityPolicy.TRANSIENT_LOCAL))
    assert rig.send(DUAL_2_4).startswith('accepted')
    rig.until(4.3)
    steady = np.max(np.abs(rig.torques(2.5, 4.3)))
    ros.remove(rig.link)
    path = str(tmp_path / 'link_controller.cdr')
    write_resume(path, 'trajectory/multisine', echoes.messages[-1])
    rig.link = ros.add(LinkControllerNode, resume_file=path)
    rig.until(7.0)
    assert np.max(np.abs(rig.torques(4.3, 7.0))) <= 1.1 * steady
    assert np.max(np.abs(rig.errors_deg(4.3, 7.0))) <= 0.05
    assert echoes.messages[-1].data == echoes.messages[0].data     # the same start (phase)
    # a file that holds no command is reported, and the controller holds
    ros.remove(rig.link)
    (tmp_path / 'bad.cdr').write_bytes(b'trajectory/multisine\nnot cdr')
    rig.link = ros.add(LinkControllerNode, resume_file=str(tmp_path / 'bad.cdr'))
    assert rig.status.wait_for(lambda messages: any(
        'rejected: resume_file' in m.data or 'are not a std_msgs/String' in m.data
        for m in messages))


def test_commands_are_answered_and_bad_ones_name_the_field(ros):
    rig = Rig(ros)
    assert rig.send({'components': [{'amplitude_deg': 5, 'frequency': -1}]}).startswith(
        'rejected: components[0].frequency')
    assert 'amplitude' in rig.send({'components': [{'amplitude': 5, 'frequency': 1}]})
    assert 'joint limit' in rig.send({'components': [{'amplitude_deg': 80, 'frequency': 1}]})
    assert rig.send({'stop': True}).startswith('accepted')
    rig.publisher.publish(String(data='{not json'))
    assert rig.status.wait_count(5, timeout=10.0)
    assert rig.status.messages[-1].data.startswith('rejected')
    assert math.isfinite(rig.sim.actuator.plant.state.q_l)


def test_stale_joint_states_are_an_error_and_leave_the_stop_to_the_drive_watchdog(ros):
    from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus
    ros.add(LinkControllerNode, state_timeout=0.05)
    commands = ros.probe(JointState, '/vts/drive/command')
    diagnostics = ros.probe(DiagnosticArray, '/diagnostics')
    states = ros.probe_node.create_publisher(JointState, '/vts/joint_states', 10)
    state = JointState(name=['link', 'drive', 'bearing'], position=[0.05, 0.0, 0.2],
                       velocity=[0.0, 0.0, 0.0], effort=[0.0, 0.0, 0.0])
    for k in range(5):
        state.header.stamp.nanosec = k * 1_000_000
        states.publish(state)
        assert commands.wait_count(k + 1, timeout=10.0)
    assert commands.messages[-1].effort[0] != 0.0
    # no more states: after the timeout the controller says so; it sends no command, which
    # would answer no state (a driver refuses it: the simulator's watchdog zeroes the drive)
    assert diagnostics.wait_for(lambda m: any(d.status[0].level == DiagnosticStatus.ERROR
                                              for d in m), timeout=10.0)
    message = diagnostics.messages[-1].status[0].message
    assert 'joint states older than 0.05 s' in message and 'watchdog' in message
    assert len(commands.messages) == 5


@pytest.fixture(scope='module')
def fuzz_rig():
    from ros_harness import RosHarness
    with RosHarness() as harness:
        yield Rig(harness)


FUZZ_TONE = st.fixed_dictionaries({'amplitude_deg': st.floats(0.0, 8.0),
                                   'frequency': st.floats(0.1, 3.0)})
FUZZ = st.one_of(
    st.fixed_dictionaries({'components': st.lists(FUZZ_TONE, min_size=1, max_size=3)}),
    st.fixed_dictionaries({'components': st.lists(st.fixed_dictionaries({
        'amplitude_deg': st.floats(allow_nan=True, allow_infinity=True) | st.text(max_size=3),
        'frequency': st.floats(allow_nan=True) | st.none()}), min_size=1, max_size=2)}),
    st.text(max_size=40), st.dictionaries(st.text(max_size=8), st.integers(), max_size=3))


def _valid_by_the_documented_rules(document):
    """Oracle: README rules for a multisine (finite, f in (0, 20] Hz, within the limits)."""
    if not isinstance(document, dict) or set(document) != {'components'}:
        return False
    tones = document['components']
    for tone in tones:
        a, f = tone.get('amplitude_deg'), tone.get('frequency')
        if not all(isinstance(v, float) and math.isfinite(v) for v in (a, f)):
            return False
        if a < 0 or not 0 < f <= 20:
            return False
    amplitude = [math.radians(t['amplitude_deg']) for t in tones]
    omega = [2 * math.pi * t['frequency'] for t in tones]
    return (sum(amplitude) <= math.radians(60)
            and sum(a * w for a, w in zip(amplitude, omega)) <= 10.0
            and sum(a * w * w for a, w in zip(amplitude, omega)) <= 200.0)


@settings(max_examples=500, deadline=None,
          suppress_health_check=[HealthCheck.function_scoped_fixture, HealthCheck.too_slow])
@given(FUZZ)
def test_fuzzed_commands_never_kill_the_node(fuzz_rig, document):
    # a valid command may be more than the drive can do at this stiffness (e.g. 8 deg at
    # 3 Hz needs ~190 N*m): the supervisor then faults; reset it so every example is judged
    if fuzz_rig.link.supervisor.mode == 'fault':
        assert fuzz_rig.reset().success
    answer = fuzz_rig.send(document)
    valid = _valid_by_the_documented_rules(document)
    if valid:
        assert answer.startswith('accepted'), answer
    else:
        assert answer.startswith('rejected: ') and len(answer) > len('rejected: ') + 5
