"""Trajectory commands in real time: parsed in the worker process, echoed from it."""

from builtin_interfaces.msg import Duration
import numpy as np
from rclpy.qos import DurabilityPolicy, QoSProfile
from sensor_msgs.msg import JointState
from std_msgs.msg import String
from trajectory_msgs.msg import JointTrajectory, JointTrajectoryPoint

from vts_control.nodes.hold_controller import HoldController
from vts_control.nodes.link_controller import LinkControllerNode
from vts_sim_node.node import VtsSimNode

ECHO = '/vts/link_controller/accepted_trajectory'
LATCHED = QoSProfile(depth=1, durability=DurabilityPolicy.TRANSIENT_LOCAL)


def sine_points(count, spacing=0.01):
    """Return ``count`` points of 5 deg at 1.6 Hz, ``spacing`` s apart."""
    times = spacing * np.arange(count)
    return times, [JointTrajectoryPoint(
        positions=[float(np.radians(5.0) * np.sin(2 * np.pi * 1.6 * t))],
        time_from_start=Duration(sec=int(t), nanosec=int(round(t % 1.0 * 1e9)) % 10 ** 9))
        for t in times]


def test_a_sampled_trajectory_in_real_time_is_echoed_by_the_worker(ros):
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
    # published by the worker's own node, not by the controller's process
    publishers = ros.probe_node.get_publishers_info_by_topic(ECHO)
    assert [(p.node_namespace, p.node_name) for p in publishers] == [
        ('/vts', 'link_controller_echo')]
