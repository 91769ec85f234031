"""``JointStatePublisher.listened``: a subscriber that joins is seen within 0.1 s of stamps."""

import rclpy
from sensor_msgs.msg import JointState

from vts_control.nodes.messages import JointStatePublisher

MS = 1_000_000      # ns


def test_a_subscriber_joining_a_20_hz_topic_is_seen_within_0_1_s_of_stamps(ros):
    # a recorder started beside a running graph: counted in calls, it waited 100 of them
    # (5 s of a 20 Hz topic) and missed the adaptation switch of a bag
    node = ros.add(lambda **kw: rclpy.create_node('slow_publisher', **kw))
    publisher = JointStatePublisher(node, 'slow_state', ['bearing'], 10)
    assert publisher.listened(0) is False
    ros.probe(JointState, '/vts/slow_state')
    assert ros.wait_for_graph(lambda: publisher.get_subscription_count() > 0, timeout=10.0)
    # in stamps, not wall time: a lock-step run decides the same way each time
    assert [publisher.listened(k * 50 * MS) for k in (1, 2, 3)] == [False, True, True]


def test_stamps_that_go_back_are_a_restarted_clock_and_looked_at_again(ros):
    node = ros.add(lambda **kw: rclpy.create_node('restarted_publisher', **kw))
    publisher = JointStatePublisher(node, 'restarted_state', ['bearing'], 10)
    assert publisher.listened(5000 * MS) is False
    ros.probe(JointState, '/vts/restarted_state')
    assert ros.wait_for_graph(lambda: publisher.get_subscription_count() > 0, timeout=10.0)
    assert publisher.listened(5050 * MS) is False       # within 0.1 s: the count it had
    assert publisher.listened(10 * MS) is True          # a new session's first stamps
