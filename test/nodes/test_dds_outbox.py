"""
The DDS outbox: writes in order from its own thread, without the GIL; counts listeners.

On a composed graph every JointState topic of the project leaves by it (the fast path's or not).
"""

import threading

import rclpy
from rclpy.serialization import serialize_message
from ros_harness import RosHarness
from sensor_msgs.msg import JointState
from std_msgs.msg import String
from vts_control.nodes.dds_outbox import DdsOutbox, REFRESH_S
from vts_control.nodes.fast_path import FastPath
from vts_control.nodes.messages import JointStatePublisher


def test_the_outbox_writes_every_message_in_order_and_drains_on_close():
    with RosHarness() as harness:
        node = harness.add(lambda **kw: rclpy.create_node('writer', **kw))
        publisher = node.create_publisher(String, 'outbox_out', 1000)
        probe = harness.probe(String, '/vts/outbox_out')
        assert harness.wait_for_graph(lambda: publisher.get_subscription_count() == 1)
        outbox = DdsOutbox()
        for index in range(500):
            outbox.post(publisher, serialize_message(String(data=str(index))))
        assert outbox.close(timeout=10.0)
        assert outbox.last_error == '' and outbox.failed == 0 and outbox.dropped == 0
        assert probe.wait_count(500, timeout=20.0)
        assert [m.data for m in probe.messages] == [str(i) for i in range(500)]
        assert 0.0 < outbox.write_max < 1.0


def test_a_watched_publishers_count_follows_a_new_listener():
    with RosHarness() as harness:
        node = harness.add(lambda **kw: rclpy.create_node('writer', **kw))
        publisher = node.create_publisher(String, 'outbox_watched', 10)
        outbox = DdsOutbox()
        watched = outbox.watch(publisher)
        assert watched.count == 0
        harness.probe(String, '/vts/outbox_watched')
        assert harness.wait_for_graph(lambda: watched.count == 1, timeout=10.0 + REFRESH_S)
        assert outbox.close()


def test_a_write_that_fails_is_counted_and_the_thread_lives_on():
    with RosHarness() as harness:
        node = harness.add(lambda **kw: rclpy.create_node('writer', **kw))
        gone = node.create_publisher(String, 'outbox_gone', 10)
        alive = node.create_publisher(String, 'outbox_alive', 10)
        probe = harness.probe(String, '/vts/outbox_alive')
        assert harness.wait_for_graph(lambda: alive.get_subscription_count() == 1)
        node.destroy_publisher(gone)          # its handle now refuses every call
        outbox = DdsOutbox()
        outbox.post(gone, serialize_message(String(data='lost')))
        outbox.post(alive, serialize_message(String(data='after')))
        assert outbox.close(timeout=10.0)
        assert outbox.failed == 1 and 'destroyed publisher' in outbox.last_error
        assert probe.wait_count(1) and probe.messages[0].data == 'after'


def test_a_full_outbox_drops_and_counts_instead_of_blocking_the_caller():
    outbox = DdsOutbox(capacity=3)
    outbox.thread = threading.current_thread()  # started, never draining: the queue fills
    for _ in range(5):
        outbox.post(None, b'')
    assert outbox.queue.qsize() == 3 and outbox.dropped == 2


def test_on_a_composed_graph_a_topic_off_the_fast_path_leaves_by_the_outbox_too():
    with RosHarness() as harness:
        node = harness.add(lambda **kw: rclpy.create_node('writer', **kw))
        path = FastPath.enable(node.context, ['/vts/joint_states'])
        try:
            publisher = JointStatePublisher(node, 'motor_state', ['drive'], 100)
            probe = harness.probe(JointState, '/vts/motor_state')
            assert harness.wait_for_graph(lambda: publisher.get_subscription_count() == 1,
                                          timeout=10.0 + REFRESH_S)
            for step in range(1, 101):
                publisher.publish(step * 1_000_000, (0.001 * step,))
            assert probe.wait_count(100, timeout=20.0)
            assert [m.position[0] for m in probe.messages] == [
                0.001 * step for step in range(1, 101)]
            assert path.outbox.close()           # drained: every write counted
            assert path.outbox.written == 100 and path.outbox.failed == 0
        finally:
            FastPath.disable(node.context)


def test_a_post_after_close_is_counted_as_dropped_not_queued():
    outbox = DdsOutbox()
    assert outbox.close()
    outbox.post(None, b'')
    assert outbox.dropped == 1 and outbox.thread is None and outbox.queue.qsize() == 0
