"""Message helpers: ``JointStatePublisher.listened``, durations."""

import rclpy
from sensor_msgs.msg import JointState

from vts_control.nodes.messages import duration_from_s, JointStatePublisher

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


def test_a_duration_just_under_a_whole_second_carries_into_the_seconds():
    # the echo of a sampled trajectory took sec = int(t) and the rounded rest mod 1e9: a time
    # 0.1 ns under 3 s came back as 2 s
    assert (duration_from_s(2.9999999999).sec, duration_from_s(2.9999999999).nanosec) == (3, 0)
    assert (duration_from_s(0.3).sec, duration_from_s(0.3).nanosec) == (0, 300_000_000)
    assert (duration_from_s(12.5).sec, duration_from_s(12.5).nanosec) == (12, 500_000_000)
