"""``JointStatePublisher.listened``: a subscriber that joins is seen within 0.1 s of wall time."""

import rclpy
from sensor_msgs.msg import JointState

from vts_control.nodes.messages import JointStatePublisher


def test_a_subscriber_joining_a_20_hz_topic_is_seen_at_the_next_calls(ros):
    # a recorder started beside a running graph: counted in calls, it waited 100 of them
    # (5 s of a 20 Hz topic) and missed the adaptation switch of a bag
    node = ros.add(lambda **kw: rclpy.create_node('slow_publisher', **kw))
    publisher = JointStatePublisher(node, 'slow_state', ['bearing'], 10)
    assert publisher.listened() is False
    ros.probe(JointState, '/vts/slow_state')
    assert ros.wait_for_graph(lambda: publisher.get_subscription_count() > 0, timeout=10.0)
    calls = []
    for _ in range(10):             # 20 Hz: one call every 50 ms
        calls.append(publisher.listened())
        if calls[-1]:
            break
        ros.wait_until(lambda: False, timeout=0.05)
    assert calls[-1] is True and len(calls) <= 4, calls
