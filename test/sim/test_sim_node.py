"""The simulator node in lock-step, launch-free: topics, determinism, watchdog, bad input."""

import math
import time

from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus
import pytest
from rclpy.node import Node
from rclpy.parameter import Parameter
from rclpy.qos import QoSProfile
from ros_harness import RosHarness
from rosgraph_msgs.msg import Clock
from sensor_msgs.msg import JointState
from std_msgs.msg import String

from vts_control.nodes.hold_controller import HoldController
from vts_sim_node.node import VtsSimNode

QOS = QoSProfile(depth=1000)


class ScriptedCommander(Node):
    """Answers each state with the commands ``script(step)`` returns ({axis: JointState})."""

    def __init__(self, script, **kwargs):
        """Subscribe to the state, publish what the script says."""
        super().__init__('scripted_commander', **kwargs)
        self.script = script
        self.pubs = {a: self.create_publisher(JointState, f'/vts/{a}/command', QOS)
                     for a in ('drive', 'bearing')}
        self.create_subscription(JointState, '/vts/joint_states', self.on_state, QOS)

    def on_state(self, msg):
        """Publish the scripted commands for this state's step."""
        step = round((msg.header.stamp.sec + msg.header.stamp.nanosec * 1e-9) * 1000)
        for axis, command in self.script(step).items():
            command.header.stamp = msg.header.stamp
            self.pubs[axis].publish(command)


def command(axis, effort, name=None):
    return JointState(name=[name or axis], effort=list(effort))


def run_hold(harness, steps, **overrides):
    harness.add(VtsSimNode, **{'initial.link_angle': 0.05, **overrides})
    harness.add(HoldController)
    states = harness.probe(JointState, '/vts/joint_states', QOS)
    truth = harness.probe(JointState, '/vts/ground_truth', QOS)
    motors = harness.probe(JointState, '/vts/motor_state', QOS)
    clock = harness.probe(Clock, '/clock', QOS)
    assert states.wait_count(steps, timeout=30.0)
    return states, truth, motors, clock


def test_lockstep_with_a_simple_controller(ros):
    states, truth, motors, clock = run_hold(ros, 600, diagnostics_period=0.1)
    diagnostics = ros.probe(DiagnosticArray, '/diagnostics')
    assert diagnostics.wait_count(1, timeout=10.0)
    stamps = [m.header.stamp.sec * 10**9 + m.header.stamp.nanosec for m in states.messages[:600]]
    first = stamps[0] // 1_000_000
    assert stamps == [k * 1_000_000 for k in range(first, first + 600)]
    assert truth.wait_count(600) and motors.wait_count(600) and clock.wait_count(600)
    assert list(states.messages[0].name) == ['link', 'drive', 'bearing']
    status = diagnostics.messages[-1].status[0]
    values = {kv.key: kv.value for kv in status.values}
    assert values['lockstep_timeouts'] == '0' and values['mode'] == 'lockstep'
    # the hold controller brings the link towards rest
    assert abs(truth.messages[599].position[0]) < 0.05


def test_lockstep_is_reproducible():
    runs = []
    for _ in range(2):
        with RosHarness() as harness:
            states, truth, _, _ = run_hold(harness, 800)
            runs.append([tuple(m.position) + tuple(m.velocity) for m in truth.messages[:800]])
    assert runs[0] == runs[1]


@pytest.mark.parametrize('live', [False, True], ids=['declared', 'set-live'])
def test_watchdog_zeroes_the_current_and_recovers(ros, live):
    stop, resume = 200, 400

    def script(step):
        commands = {'bearing': command('bearing', [0.0])}
        if not stop <= step < resume:
            commands['drive'] = command('drive', [5.0])
        return commands
    timeout = {} if live else {'watchdog.timeout': 0.02}
    sim = ros.add(VtsSimNode, **{'lockstep.required_commands': ['bearing'],
                                 'diagnostics_period': 0.01, **timeout})
    if live:        # before the clock starts: the watchdogs and the messages take it
        assert sim.set_parameters([Parameter('watchdog.timeout', value=0.02)])[0].successful
    ros.add(lambda **kw: ScriptedCommander(script, **kw))
    motors = ros.probe(JointState, '/vts/motor_state', QOS)
    diagnostics = ros.probe(DiagnosticArray, '/diagnostics', QOS)
    assert motors.wait_count(600, timeout=30.0)
    current = {round((m.header.stamp.sec + m.header.stamp.nanosec * 1e-9) * 1000): m.position[0]
               for m in motors.messages}
    assert abs(current[stop - 1]) > 0.5
    # The last command arrived at step stop - 1 and the timeout is 20 steps: the setpoint is
    # zeroed at the first step past it, and the 1 kHz current loop has the current below
    # 1 % of its value (10 mA) two control periods after the timeout, and ~0 after that.
    expired = stop - 1 + 20
    assert abs(current[expired + 2]) < 0.01
    assert all(abs(current[k]) < 1e-4 for k in range(expired + 3, resume))
    assert all(abs(current[k]) > 0.5 for k in range(resume + 2, 600))
    levels = [(round(d.header.stamp.sec * 1000 + d.header.stamp.nanosec / 1e6),
               d.status[0]) for d in diagnostics.messages]
    # the start is no trip: nothing was commanded yet (it said ERROR in every demo bag)
    assert levels[0][1].level == DiagnosticStatus.WARN, levels[0][1].message
    assert 'waiting for the first drive and bearing command' in levels[0][1].message
    errors = [status for step, status in levels if stop + 25 <= step < resume]
    assert errors and all(s.level == DiagnosticStatus.ERROR and 'drive' in s.message
                          and 'command for more than 0.02 s' in s.message for s in errors)
    assert any(s.level == DiagnosticStatus.OK for step, s in levels if step > resume + 5)
    last = {kv.key: kv.value for kv in diagnostics.messages[-1].status[0].values}
    assert (last['watchdog_trips'], last['watchdog_trips_drive'],
            last['watchdog_trips_bearing']) == ('1', '1', '0')


def test_bad_commands_are_rejected_or_clamped_and_the_sim_keeps_running(ros):
    bad = {100: command('drive', [math.nan]), 101: command('drive', [1.0], name='elbow'),
           102: command('drive', [1.0, 2.0]), 103: command('drive', [math.inf]),
           104: command('drive', [1e6])}

    def script(step):
        return {'bearing': command('bearing', [0.0]),
                'drive': bad.get(step, command('drive', [3.0] if step < 104 else [1e6]))}
    ros.add(VtsSimNode, **{'diagnostics_period': 0.05})
    ros.add(lambda **kw: ScriptedCommander(script, **kw))
    status = ros.probe(String, '/vts/vts_sim_node/status', QOS)
    truth = ros.probe(JointState, '/vts/ground_truth', QOS)
    diagnostics = ros.probe(DiagnosticArray, '/diagnostics', QOS)
    assert truth.wait_count(300, timeout=30.0)
    assert status.wait_count(5, timeout=5.0)
    texts = [m.data for m in status.messages]
    assert any('nan' in t and 'not finite' in t for t in texts)
    assert any("'elbow'" in t for t in texts)
    assert any('effort has 2 values' in t for t in texts)
    assert any('clamped' in t and '1e+06' in t and '88' in t for t in texts)
    by_step = {round(m.header.stamp.sec * 1000 + m.header.stamp.nanosec / 1e6): m
               for m in truth.messages}
    # the torque stays on the last good command (3 N*m) through the rejected ones
    assert by_step[103].effort[1] == pytest.approx(3.0, rel=1e-3)
    assert by_step[250].effort[1] == pytest.approx(88.0, rel=1e-3)   # clamped at the limit
    values = {kv.key: kv.value for kv in diagnostics.messages[-1].status[0].values}
    assert int(values['rejected']) == 4 and int(values['clamped']) >= 100


def test_invalid_parameters_are_refused_with_name_and_range(ros):
    with pytest.raises(Exception, match='plant.link_inertia'):
        ros.add(VtsSimNode, **{'plant.link_inertia': -1.0})
    # physics steps that do not fill the period ran the plant's time 1-20 % off the stamps
    with pytest.raises(ValueError, match='physics_step = 0.0006 s: must divide'):
        ros.add(VtsSimNode, physics_step=6e-4)
    with pytest.raises(ValueError, match='must divide the control period 1 / control_rate'):
        ros.add(VtsSimNode, control_rate=300.0)
    # a bearing start off the rod was clamped to an end stop (0: a ZeroDivisionError)
    for start in (0.0, 0.75):
        with pytest.raises(ValueError, match=f'initial.bearing_position = {start:g} m: allowed'):
            ros.add(VtsSimNode, **{'initial.bearing_position': start})
    with pytest.raises(ValueError, match='initial.link_angle = nan'):
        ros.add(VtsSimNode, **{'initial.link_angle': math.nan})
    with pytest.raises(ValueError, match="mode = 'fast'"):
        ros.add(VtsSimNode, mode='fast')
    sim = ros.add(VtsSimNode)
    result = sim.set_parameters([Parameter('watchdog.timeout', value=-1.0)])[0]
    assert not result.successful and 'watchdog.timeout' in result.reason or 'range' in (
        result.reason)
    assert sim.get_parameter('watchdog.timeout').value == 0.05


def test_a_live_lock_step_wait_timeout_retimes_its_check(ros):
    # the check ran every wait_timeout / 5 of the start-up value: 0.1 s, whatever was set
    sim = ros.add(VtsSimNode)
    assert sim.clock.wait_timer.timer_period_ns == 100_000_000
    assert sim.set_parameters([Parameter('lockstep.wait_timeout', value=0.05)])[0].successful
    assert sim.clock.wait_timer.timer_period_ns == 10_000_000


def test_a_stall_of_the_whole_process_delays_a_step_but_never_times_it_out(ros):
    # a loaded machine (two test workers on two cores) can starve the one executor of a composed
    # graph for longer than the wait timeout, here between a state and its answer; the answer
    # must still step the clock (the executor runs it before the overdue wait check)
    sim = ros.add(VtsSimNode, **{'lockstep.pause_at': 0.4})
    stalled = []

    def script(step):
        if step == 100:
            stalled.append(step)
            end = time.monotonic() + 3.0 * sim.settings.wait_timeout
            while time.monotonic() < end:    # hold the executor, as a descheduled process
                pass
        return {'drive': command('drive', [0.0]), 'bearing': command('bearing', [0.0])}

    ros.add(lambda **kw: ScriptedCommander(script, **kw))
    ros.probe_node.create_timer(0.02, ros.check_waits)
    assert ros.wait_until(lambda: sim.paused and sim.answered(), timeout=30.0)
    assert stalled and sim.step == 400
    assert sim.clock.timeouts == 0
    assert sim.counts['drive_commands'] == sim.counts['bearing_commands'] == sim.step + 1


def test_a_command_that_never_comes_times_out_names_itself_and_the_clock_runs_on(ros, capfd):
    sim = ros.add(VtsSimNode, **{'lockstep.pause_at': 0.2})

    def script(step):        # the bearing's answer to step 50 never comes
        answer = {'drive': command('drive', [0.0]), 'bearing': command('bearing', [0.0])}
        return {'drive': answer['drive']} if step == 50 else answer

    ros.add(lambda **kw: ScriptedCommander(script, **kw))
    ros.probe_node.create_timer(0.02, ros.check_waits)
    assert ros.wait_until(lambda: sim.paused and sim.answered(), timeout=30.0)
    assert sim.step == 200 and sim.clock.timeouts == 1
    assert sim.counts['bearing_commands'] == sim.step and sim.counts['drive_commands'] == 201
    err = capfd.readouterr().err
    assert 'lock-step: step 50 waited' in err
    assert 'for bearing (lockstep.wait_timeout = 0.5 s)' in err


def test_pause_at_holds_the_lockstep_clock_at_that_step_and_resumes(ros):
    sim = ros.add(VtsSimNode, **{'lockstep.pause_at': 0.25})
    ros.add(HoldController)
    ros.probe_node.create_timer(0.02, ros.check_waits)
    assert ros.wait_until(lambda: sim.paused and sim.answered(), timeout=30.0)
    assert sim.step == 250
    ros.spin_for(0.3)                        # negative check: the clock stands still
    assert sim.step == 250
    assert sim.set_parameters([Parameter('lockstep.pause_at', value=0.4)])[0].successful
    assert ros.wait_until(lambda: sim.paused and sim.answered(), timeout=30.0)
    assert sim.step == 400 and sim.clock.timeouts == 0
    result = sim.set_parameters([Parameter('lockstep.pause_at', value=float('inf'))])[0]
    assert not result.successful and 'lockstep.pause_at = inf' in result.reason
    sim.set_parameters([Parameter('lockstep.pause_at', value=-1.0)])
    assert ros.wait_until(lambda: sim.step >= 600, timeout=30.0)
