"""Several actuators in one ROS graph: namespaces, one lock-step clock, one bag, no crosstalk."""

import contextlib
import io
import json
import os
import subprocess
import sys

import rclpy
from rclpy.parameter import Parameter
from rclpy.task import Future
from ros_harness import next_domain_id
from sensor_msgs.msg import JointState
from std_msgs.msg import String
from vts_children import vts_env

from vts_control.bringup.composed import ComposedGraph
from vts_control.cli.main import main as vts
from vts_control.nodes.recorder import RecorderNode
from vts_control.nodes.runner import spin_until

ACTUATORS = {'/a': (56.3, 1.6, 70.817), '/b': (100.0, 2.0, 124.252)}   # K_s0, f, K_s at f


def test_two_actuators_in_lockstep_settle_apart_and_share_one_bag(tmp_path):
    os.environ['ROS_DOMAIN_ID'] = str(next_domain_id())
    context = rclpy.Context()
    graph = ComposedGraph(lockstep=True, context=context, namespaces=tuple(ACTUATORS), overrides={
        **{f'{ns}/vts_sim_node': {'initial.bearing_position': 15.0 / k0}
           for ns, (k0, _, _) in ACTUATORS.items()},
        'stiffness_controller': {'enabled': True}})
    bag = tmp_path / 'two'
    recorder = RecorderNode(context=context, namespace='/a', parameter_overrides=[
        Parameter('output', value=str(bag)), Parameter('use_sim_time', value=True),
        Parameter('namespaces', value=list(ACTUATORS))])
    graph.add_side_node(recorder)
    probe = rclpy.create_node('probe', context=context)
    graph.add_side_node(probe)
    publishers = {ns: probe.create_publisher(String, f'{ns}/trajectory/multisine', 10)
                  for ns in ACTUATORS}
    master = graph.actuators['/a']['vts_sim_node']
    master.set_parameters([Parameter('lockstep.pause_at', value=8.0)])
    reached = Future()         # the clock holds at 8 s once every command of that step is in
    probe.create_timer(0.02, lambda: master.paused and master.answered() and (
        not reached.done()) and reached.set_result(True))
    try:
        assert graph.connect(timeout=20.0, ready=lambda: recorder.caught_up() and all(
            p.get_subscription_count() for p in publishers.values())) == []
        graph.start_clock()
        for ns, (_, frequency, _) in ACTUATORS.items():
            publishers[ns].publish(String(data=json.dumps(
                {'components': [{'amplitude_deg': 5, 'frequency': frequency}]})))
        assert spin_until(graph.executor, reached, 120.0)
        sims = {ns: graph.actuators[ns]['vts_sim_node'] for ns in ACTUATORS}
        # one clock: both stepped together, and neither waited for the other's commands
        assert sims['/a'].step == sims['/b'].step and sims['/a'].clock.timeouts == 0
        for ns, (_, _, target) in ACTUATORS.items():
            sim = sims[ns]
            stiffness = sim.actuator.plant.stiffness()
            assert abs(stiffness / target - 1.0) < 0.02, (ns, stiffness)
            # no message crossed: each sim took exactly its own controllers' commands
            link = graph.actuators[ns]['link_controller']
            assert sim.counts['drive_commands'] == link.counts['states'], ns
            assert sim.counts['rejected'] == 0, ns
    finally:
        recorder.destroy_node()
        graph.close()
    out = io.StringIO()
    with contextlib.redirect_stdout(out):
        assert vts(['energy', str(bag), '--json']) == 0
    report = json.loads(out.getvalue())
    assert set(report) == set(ACTUATORS)
    for ns, (_, frequency, _) in ACTUATORS.items():
        assert abs(report[ns]['period_s'] - 1.0 / frequency) < 0.01 / frequency
        assert len(report[ns]['oscillations']) >= 5


def test_a_node_started_under_a_namespace_talks_only_there():
    # as `ros2 run vts_control vts_sim_node --ros-args -r __ns:=/x` would start it
    env = vts_env(next_domain_id())
    args = ['--ros-args', '-r', '__ns:=/x']
    children = [subprocess.Popen([sys.executable, '-m', module, *args], env=env,
                                 stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
                for module in ('vts_sim_node.node', 'vts_control.nodes.link_controller',
                               'vts_control.nodes.hold_controller')]
    context = rclpy.Context()
    rclpy.init(context=context, domain_id=int(env['ROS_DOMAIN_ID']))
    node = rclpy.create_node('probe', context=context)
    states = []
    node.create_subscription(JointState, '/x/joint_states', states.append, 100)
    from rclpy.experimental import EventsExecutor
    executor = EventsExecutor(context=context)
    executor.add_node(node)
    expected = {'/x/joint_states', '/x/drive/command', '/x/bearing/command',
                '/x/link_reference'}
    done = Future()

    def check():
        names = {name for name, _ in node.get_topic_names_and_types()}
        if len(states) >= 100 and expected <= names and not done.done():
            done.set_result(names)
    node.create_timer(0.05, check)
    try:
        assert spin_until(executor, done, 60.0), 'no states on /x/joint_states'
        ours = {n for n in done.result()
                if n not in ('/rosout', '/parameter_events', '/diagnostics', '/clock')}
        assert all(n.startswith('/x/') for n in ours), sorted(ours)
    finally:
        for child in children:
            child.terminate()       # processes this test started, by PID
        for child in children:
            try:
                child.wait(timeout=30.0)
            except subprocess.TimeoutExpired:   # (each node ends itself 10 s after SIGTERM)
                child.kill()
                child.wait()
                raise
        executor.shutdown(timeout_sec=2.0)
        node.destroy_node()
        context.try_shutdown()
