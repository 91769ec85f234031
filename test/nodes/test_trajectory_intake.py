"""Trajectory commands in real time: taken, parsed and echoed by the intake process."""

import json
import os
import select
import subprocess
import sys

import numpy as np
from rclpy.qos import DurabilityPolicy, QoSProfile
from ros_harness import next_domain_id
from sensor_msgs.msg import JointState
from std_msgs.msg import String
from trajectory_msgs.msg import JointTrajectory, JointTrajectoryPoint
from vts_children import vts_env

from vts_control.nodes.guard import MAX_MESSAGE_BYTES
from vts_control.nodes.hold_controller import HoldController
from vts_control.nodes.link_controller import LinkControllerNode
from vts_control.nodes.messages import duration_from_s
from vts_sim_node.node import VtsSimNode

ECHO = '/vts/link_controller/accepted_trajectory'
LATCHED = QoSProfile(depth=1, durability=DurabilityPolicy.TRANSIENT_LOCAL)


def sine_points(count, spacing=0.01):
    """Return ``count`` points of 5 deg at 1.6 Hz, ``spacing`` s apart."""
    times = spacing * np.arange(count)
    return times, [JointTrajectoryPoint(
        positions=[float(np.radians(5.0) * np.sin(2 * np.pi * 1.6 * t))],
        time_from_start=duration_from_s(float(t))) for t in times]


def test_in_real_time_the_intake_process_takes_the_commands_and_echoes_them(ros):
    ros.add(VtsSimNode, mode='realtime')
    link = ros.add(LinkControllerNode)
    ros.add(HoldController, axes=['bearing'])
    states = ros.probe(JointState, '/vts/joint_states')     # wakes the waits below
    status = ros.probe(String, '/vts/link_controller/status')
    echo = ros.probe(JointTrajectory, ECHO, LATCHED)
    command = ros.probe_node.create_publisher(JointTrajectory, '/vts/trajectory', 10)
    assert states.wait_for(lambda m: link.now is not None and command.get_subscription_count(),
                           timeout=30.0)
    times, points = sine_points(2000)
    sent = JointTrajectory(joint_names=['link'], points=points)
    for _ in range(5):       # a message published before the match is lost (volatile)
        command.publish(sent)
        if status.wait_for(lambda m: any(x.data == 'accepted: trajectory of 2000 points'
                                         for x in m), timeout=5.0):
            break
    assert [m.data for m in status.messages if m.data.startswith('rejected')] == []
    assert echo.wait_count(1, timeout=30.0)
    got = echo.messages[0]
    assert [p.positions[0] for p in got.points] == [p.positions[0] for p in points]
    assert [p.time_from_start for p in got.points] == [p.time_from_start for p in points]
    start = got.header.stamp.sec + got.header.stamp.nanosec * 1e-9
    assert 0.0 < start <= link.now + 1e-9        # the start the controller chose
    # taken and echoed by the intake's own node: nothing big enters the controller's process
    intake = [('/vts', 'link_controller_intake')]
    assert [(p.node_namespace, p.node_name)
            for p in ros.probe_node.get_publishers_info_by_topic(ECHO)] == intake
    for topic in ('/vts/trajectory', '/vts/trajectory/multisine'):
        assert [(s.node_namespace, s.node_name)
                for s in ros.probe_node.get_subscriptions_info_by_topic(topic)] == intake
    # what the intake refuses is said on the controller's ~/status, with the value and limit
    document = ros.probe_node.create_publisher(String, '/vts/trajectory/multisine', 10)
    assert ros.wait_until(lambda: document.get_subscription_count() > 0, timeout=10.0)
    count = len(status.messages)
    document.publish(String(data='{"x": "' + 'y' * (1 << 20) + '"}'))
    document.publish(String(data='{"components": [{"amplitude_deg": 5, "frequency": -1}]}'))
    assert status.wait_for(lambda m: len(m) >= count + 2, timeout=10.0)
    said = [m.data for m in status.messages[count:]]
    assert said[0].startswith('rejected a message on /vts/trajectory/multisine: 10485'), said
    assert said[0].endswith(f'bytes exceed the limit of {MAX_MESSAGE_BYTES} bytes'), said
    assert said[1].startswith('rejected: ') and '-1' in said[1], said


def _spawned_children():
    """Return the PIDs of this process's children started by multiprocessing's spawn."""
    children = []
    for entry in filter(str.isdigit, os.listdir('/proc')):
        try:
            with open(f'/proc/{entry}/stat', encoding='utf-8') as stat:
                parent = int(stat.read().rsplit(')', 1)[1].split()[1])
            with open(f'/proc/{entry}/cmdline', 'rb') as cmdline:
                spawned = b'spawn_main' in cmdline.read()
        except (OSError, IndexError, ValueError):
            continue
        if parent == os.getpid() and spawned:
            children.append(int(entry))
    return children


def test_an_intake_process_that_dies_is_said_at_the_next_state(ros):
    # the controller took no command any more, and said nothing
    import signal
    ros.add(VtsSimNode, mode='realtime')
    link = ros.add(LinkControllerNode)
    ros.add(HoldController, axes=['bearing'])
    states = ros.probe(JointState, '/vts/joint_states')
    status = ros.probe(String, '/vts/link_controller/status')
    assert states.wait_for(lambda m: link.intake.worker is not None
                           and link.intake.worker.done(), timeout=30.0)
    before = set(_spawned_children())
    assert before, 'no intake process found'
    for pid in before:              # the intake worker (ours: this test's ros harness)
        os.kill(pid, signal.SIGKILL)
    assert status.wait_for(lambda m: any('the command intake process ended' in x.data
                                         for x in m), timeout=30.0)
    assert link.guard.errors >= 1


CONTROLLER = """
import multiprocessing, sys
from vts_control.core.trajectory_commands import CommandLimits
from vts_control.nodes.intake_worker import start_worker, stop_worker
if __name__ == '__main__':
    results, sending = multiprocessing.get_context('spawn').Pipe(duplex=False)
    names = {'trajectory/multisine': '/t/multisine', 'trajectory': '/t/trajectory',
             'echo': '/t/echo', 'namespace': '/t', 'node': 'controller'}
    pool = start_worker(sending, names, int(sys.argv[1]), CommandLimits(default_ramp=1.0))
    print([child.pid for child in multiprocessing.active_children()], flush=True)
    sys.stdin.read()                   # until the test closes it: then stop cleanly
    pool.submit(stop_worker).result()
    pool.shutdown()
"""


def start_controller(tmp_path, domain_id, *ros_args):
    """Start a process that runs an intake as the controller does; return it, the intake's pid."""
    script = tmp_path / 'controller.py'
    script.write_text(CONTROLLER)
    controller = subprocess.Popen([sys.executable, str(script), str(domain_id), *ros_args],
                                  stdin=subprocess.PIPE, stdout=subprocess.PIPE, text=True,
                                  env=vts_env())
    assert select.select([controller.stdout], [], [], 60.0)[0], 'no intake started'
    workers = json.loads(controller.stdout.readline())
    assert len(workers) == 1
    return controller, workers[0]


def test_the_intake_node_keeps_its_name_under_the_controllers_remappings(ros, tmp_path):
    # started as vts up starts a node; the worker is handed the controller's command line
    controller, _ = start_controller(tmp_path, ros.domain_id, '--ros-args', '-r',
                                     '__node:=link_controller', '-r', '__ns:=/elsewhere')
    try:
        ros.probe_node.create_timer(0.05, ros.check_waits)        # re-asks the graph

        def names():
            return ros.probe_node.get_node_names_and_namespaces()
        found = ros.wait_until(lambda: ('controller_intake', '/t') in names(), timeout=30.0)
        assert found and ('link_controller', '/elsewhere') not in names(), names()
    finally:
        controller.stdin.close()
        assert controller.wait(timeout=30) == 0


def test_the_intake_process_of_a_killed_controller_ends_too(tmp_path):
    # SIGKILL leaves no time to stop it; an orphan would go on taking the commands
    controller, pid = start_controller(tmp_path, next_domain_id())
    try:
        worker = os.pidfd_open(pid)             # readable once that process has ended
        try:
            assert not select.select([worker], [], [], 0.0)[0]
            controller.kill()
            assert select.select([worker], [], [], 20.0)[0], 'the intake outlived it'
        finally:
            os.close(worker)
    finally:
        controller.kill()
        controller.wait(timeout=30)
