"""Lock-step is a simulator's /clock, not any /clock on the domain."""

import rclpy
from rosgraph_msgs.msg import Clock

from vts_control.nodes.link_controller import LinkControllerNode


def test_a_foreign_clock_publisher_leaves_a_real_time_controller_in_real_time(ros):
    # ros2 bag play --clock on the domain switched a real-time graph's stale-state check off
    link = ros.add(LinkControllerNode)
    player = ros.add(lambda **kw: rclpy.create_node('rosbag2_player', **kw))
    player.create_publisher(Clock, '/clock', 10)
    assert ros.wait_for_graph(lambda: link.count_publishers('/clock') == 1)
    assert link.clock_watch.refresh() is False and not link.clock_watch.lockstep
    sim = ros.add(lambda **kw: rclpy.create_node('vts_sim_node', **{**kw, 'namespace': '/a'}))
    sim.create_publisher(Clock, '/clock', 10)      # the clock master of another actuator
    assert ros.wait_for_graph(lambda: link.count_publishers('/clock') == 2)
    assert link.clock_watch.refresh() is True and link.clock_watch.lockstep
