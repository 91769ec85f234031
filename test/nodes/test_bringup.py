"""``vts up``: the node set in separate processes (and composed), launch-free."""

import os
import signal
import subprocess
import sys

from diagnostic_msgs.msg import DiagnosticArray
from rclpy.task import Future
from rosgraph_msgs.msg import Clock
from sensor_msgs.msg import JointState

from vts_control.bringup.composed import ComposedGraph
from vts_control.nodes.runner import spin_until

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
TOPICS = (('/vts/joint_states', JointState), ('/vts/motor_state', JointState),
          ('/vts/ground_truth', JointState), ('/vts/drive/command', JointState),
          ('/vts/bearing/command', JointState), ('/clock', Clock),
          ('/diagnostics', DiagnosticArray))


def test_processes_mode_all_topics_flow_and_sigint_stops_every_node(ros):
    probes = {topic: ros.probe(kind, topic) for topic, kind in TOPICS}
    env = {**os.environ, 'ROS_DOMAIN_ID': str(ros.domain_id), 'PYTHONPATH': ROOT}
    up = subprocess.Popen([sys.executable, '-m', 'vts_control.cli.main', 'up', '--processes',
                           '--lockstep'], env=env, stdout=subprocess.PIPE,
                          stderr=subprocess.STDOUT, text=True)
    try:
        assert ros.wait_until(lambda: all(len(p.messages) >= 50 for p in probes.values()
                                          if p is not probes['/diagnostics']), timeout=60.0)
        assert probes['/diagnostics'].wait_count(1, timeout=30.0)
    finally:
        up.send_signal(signal.SIGINT)
        output, _ = up.communicate(timeout=30.0)
    assert up.returncode == 0, output
    assert 'graph connected' in output and 'clock started' in output
    assert 'stopped: vts_sim_node (0), hold_controller (0)' in output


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
        assert sim.counts['lockstep_timeouts'] == 0 and sim.step >= 2000
    finally:
        graph.close()
