"""``vts up``: the node set in separate processes (and composed), launch-free."""

import os
import signal

from diagnostic_msgs.msg import DiagnosticArray
import pytest
from rclpy.task import Future
from ros_harness import next_domain_id
from rosgraph_msgs.msg import Clock
from sensor_msgs.msg import JointState

from vts_children import clean_shared_memory, read_until, vts_child, vts_env

from vts_control.bringup.composed import ComposedGraph
from vts_control.nodes.runner import spin_until

TOPICS = (('/vts/joint_states', JointState), ('/vts/motor_state', JointState),
          ('/vts/ground_truth', JointState), ('/vts/drive/command', JointState),
          ('/vts/bearing/command', JointState), ('/vts/link_reference', JointState),
          ('/vts/dominant_tone', JointState), ('/clock', Clock),
          ('/diagnostics', DiagnosticArray))


def test_processes_mode_all_topics_flow_and_sigint_stops_every_node(ros):
    probes = {topic: ros.probe(kind, topic) for topic, kind in TOPICS}
    # a wake-up latency asked for outside real time is one line, and the graph runs
    up = vts_child('up', '--processes', '--lockstep', '--cpu-latency', '0',
                   env=vts_env(ros.domain_id))
    try:
        assert ros.wait_until(lambda: all(len(p.messages) >= 50 for p in probes.values()
                                          if p is not probes['/diagnostics']), timeout=60.0)
        assert probes['/diagnostics'].wait_count(1, timeout=30.0)
    finally:
        up.send_signal(signal.SIGINT)
        output, _ = up.communicate(timeout=30.0)
    assert up.returncode == 0, output
    assert 'graph connected' in output and 'clock started' in output
    assert output.count('CPU wake-up latency') + output.count('--cpu-latency') == 1, output
    assert ('vts up: --cpu-latency 0: the wake-up latency is held with --rt-priority in real '
            'time only; not held\n') in output
    assert ('stopped: /vts/vts_sim_node (0), /vts/link_controller (0), /vts/tone_estimator '
            '(0), /vts/stiffness_controller (0)') in output


def test_composed_mode_waits_for_the_graph_then_runs_lockstep(ros):
    graph = ComposedGraph(lockstep=True, context=ros.context)
    try:
        assert graph.connect(timeout=10.0) == []
        sim = graph.nodes['vts_sim_node']
        assert not sim.started          # nothing steps before the bring-up starts the clock
        reached = Future()
        sim.create_subscription(JointState, '/vts/joint_states', lambda msg: (
            msg.header.stamp.sec >= 2 and not reached.done() and reached.set_result(True)), 10)
        graph.start_clock()
        assert spin_until(graph.executor, reached, 30.0)
        assert sim.clock.timeouts == 0 and sim.step >= 2000
    finally:
        graph.close()


def _shm_files():
    return {name for name in os.listdir('/dev/shm') if name.startswith('fastrtps')}


@pytest.mark.exclusive          # it reads all of /dev/shm: alone, after the parallel part
def test_processes_mode_reports_a_dead_node_and_restarts_it():
    # A SIGKILLed process cannot release its Fast DDS shared memory. These nodes talk over
    # UDP on loopback (an XML profile) and no participant of this test process takes part;
    # zombie segments are removed with `fastdds shm clean` at the end, after which only
    # Fast DDS port files (which it reuses) may remain.
    before = _shm_files()
    up = vts_child('up', '--processes', '--lockstep', '--restart', '1',
                   env=vts_env(next_domain_id(), udp_only=True))
    lines = []
    try:
        started = read_until(up.stdout, 'started /vts/stiffness_controller', lines)
        pid = int(started.split('pid ')[1].rstrip(')\n'))
        assert read_until(up.stdout, 'clock started', lines)
        os.kill(pid, signal.SIGKILL)        # a process this test started (through vts up)
        assert read_until(
            up.stdout, f'/vts/stiffness_controller (pid {pid}) exited with status -9', lines)
        assert read_until(up.stdout, 'restarting /vts/stiffness_controller (1/1)', lines)
        assert read_until(up.stdout, 'started /vts/stiffness_controller', lines)
    finally:
        up.send_signal(signal.SIGINT)
        output, _ = up.communicate(timeout=30.0)
    assert up.returncode == 0, ''.join(lines) + output
    clean_shared_memory()
    assert {f for f in _shm_files() - before if not f.startswith('fastrtps_port')} == set()


def test_composed_in_real_time_the_clock_starts_once_commands_are_taken(ros):
    from std_msgs.msg import String
    graph = ComposedGraph(lockstep=False, context=ros.context)
    try:
        assert graph.connect() == []
        link = graph.nodes['link_controller']
        # before any state: the controller's intake process has subscribed already
        assert link.count_subscribers('/vts/trajectory/multisine') > 0
        assert link.count_subscribers('/vts/trajectory') > 0
        assert not graph.nodes['vts_sim_node'].started
        accepted = Future()
        link.create_subscription(String, '~/status', lambda msg: msg.data.startswith(
            'accepted') and not accepted.done() and accepted.set_result(True), 10)
        sender = link.create_publisher(String, '/vts/trajectory/multisine', 10)
        matched = Future()
        link.create_timer(0.01, lambda: sender.get_subscription_count() and (
            not matched.done() and matched.set_result(True)))
        assert spin_until(graph.executor, matched, 10.0)
        graph.start_clock()
        sender.publish(String(data='{"components": [{"amplitude_deg": 5, "frequency": 1.6}]}'))
        assert spin_until(graph.executor, accepted, 30.0), 'the first command was lost'
    finally:
        graph.close()


def _session_members(sid):
    """Return the PIDs of the live processes in session ``sid`` (this machine's /proc)."""
    members = []
    for entry in os.listdir('/proc'):
        try:
            with open(f'/proc/{entry}/stat', encoding='utf-8') as stat:
                fields = stat.read().rsplit(')', 1)[1].split()
        except (OSError, IndexError, ValueError):
            continue
        if entry.isdigit() and int(fields[3]) == sid and fields[0] != 'Z':
            members.append(int(entry))
    return members


def test_composed_real_time_refusing_a_parameter_exits_2_with_one_line_and_no_child(tmp_path):
    # the tone estimator is spawned before the stiffness controller is built; the refusal
    # was a traceback, and the estimator's process ran on after vts up
    import subprocess
    from vts_children import VTS
    params = tmp_path / 'bad.yaml'
    params.write_text('/vts/stiffness_controller:\n  ros__parameters:\n'
                      '    schedule.advance: -1.0\n', encoding='utf-8')
    up = subprocess.Popen([*VTS, 'up', '--composed', '--params', str(params), '--duration', '20'],
                          env=vts_env(next_domain_id()), stdout=subprocess.PIPE,
                          stderr=subprocess.PIPE, text=True, start_new_session=True)
    try:
        out, err = up.communicate(timeout=60.0)
    finally:
        if up.poll() is None:
            up.kill()
    assert up.returncode == 2, (out, err)
    errors = [line for line in err.splitlines() if line.startswith('vts up: error:')]
    assert len(errors) == 1 and 'schedule.advance' in errors[0] and 'Traceback' not in err, err
    assert _session_members(up.pid) == []


def test_ctrl_c_during_the_bring_up_stops_every_node_and_restarts_none(tmp_path):
    # a terminal's Ctrl-C reaches the whole process group: the children ended, --restart
    # restarted them, and vts up waited 30 s for a graph that was stopping
    import subprocess
    from vts_children import VTS
    up = subprocess.Popen([*VTS, 'up', '--processes', '--lockstep', '--restart', '2'],
                          env=vts_env(next_domain_id()), stdout=subprocess.PIPE,
                          stderr=subprocess.STDOUT, text=True, start_new_session=True)
    lines = []
    try:
        assert read_until(up.stdout, 'started /vts/stiffness_controller', lines)
        os.killpg(up.pid, signal.SIGINT)
        out, _ = up.communicate(timeout=40.0)
    finally:
        if up.poll() is None:
            up.kill()
    text = ''.join(lines) + out
    assert up.returncode == 0, text
    assert 'restarting' not in text and 'stopped before the graph was up (SIGINT)' in text, text
    assert _session_members(up.pid) == []
