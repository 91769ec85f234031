"""
``vts_recorder``: record topics to a rosbag2 directory with MCAP storage.

Subscribes with ``raw=True`` (the exact CDR bytes) to the chosen topics — by default every
``/vts/*`` topic and ``/diagnostics``, discovered as they appear — with the publishers'
reliability, and writes them with the node clock's time (sim time in lock-step, where the
bring-up sets ``use_sim_time``). Counts per topic are logged and published on ``~/status``
when the bag is closed (on SIGINT/SIGTERM or node destruction).
"""

import importlib

from rclpy.clock import Clock, ClockType
from rclpy.node import Node
from rclpy.qos import QoSProfile, ReliabilityPolicy
from std_msgs.msg import String
from vts_control.bag.writer import BagWriter
from vts_control.nodes.ros_params import declare
from vts_control.nodes.runner import run_node

DEFAULT_PREFIXES = ('/vts/', '/diagnostics')


def message_class(type_name):
    """Import a message class from its ROS name, ``pkg/msg/Name``."""
    package, _, name = type_name.split('/')
    return getattr(importlib.import_module(f'{package}.msg'), name)


class RecorderNode(Node):
    """Record topics into a bag; see the module docstring."""

    def __init__(self, **kwargs):
        """Open the bag (refusing an existing path) and start discovering topics."""
        super().__init__('vts_recorder', **kwargs)
        output = declare(self, 'output', '', 'bag directory to create (must not exist)')
        if not output:
            raise ValueError('parameter output is empty: give the bag directory to create')
        self.topics = list(declare(self, 'topics', [''], 'topics to record ([""]: every '
                                   '/vts/* topic and /diagnostics)'))
        self.topics = [t for t in self.topics if t]
        self.report_every = int(declare(self, 'report_every', 0,
                                        'log the total every N messages (0: never)'))
        self.total = 0
        self.bag = BagWriter(output)
        self.subscriptions_ = {}
        self.status_pub = self.create_publisher(String, '~/status', 10)
        self.discover()
        self.create_timer(0.2, self.discover, clock=Clock(clock_type=ClockType.STEADY_TIME))

    def wanted(self, topic):
        """Tell whether ``topic`` is to be recorded."""
        if self.topics:
            return topic in self.topics
        return topic.startswith(DEFAULT_PREFIXES) and not topic.startswith('/vts_recorder')

    def discover(self):
        """Subscribe to every wanted topic that has a publisher and is not recorded yet."""
        for topic, types in self.get_topic_names_and_types():
            if topic in self.subscriptions_ or not self.wanted(topic) or not types:
                continue
            publishers = self.get_publishers_info_by_topic(topic)
            if not publishers:
                continue
            best_effort = any(p.qos_profile.reliability == ReliabilityPolicy.BEST_EFFORT
                              for p in publishers)
            qos = QoSProfile(depth=1000, reliability=(ReliabilityPolicy.BEST_EFFORT
                                                      if best_effort else
                                                      ReliabilityPolicy.RELIABLE))
            self.bag.add_topic(topic, types[0])
            self.subscriptions_[topic] = self.create_subscription(
                message_class(types[0]), topic,
                lambda data, topic=topic: self.record(topic, data), qos, raw=True)

    def record(self, topic, data):
        """Write one message's bytes at the node clock's time."""
        self.bag.write(topic, self.get_clock().now().nanoseconds, data)
        self.total += 1
        if self.report_every and self.total % self.report_every == 0:
            self.get_logger().info(f'recorded {self.total} messages')

    def destroy_node(self):
        """Close the bag (metadata.yaml is written) and report the counts."""
        if self.bag.writer is not None:
            self.bag.close()
            summary = ', '.join(f'{t}: {n}' for t, n in sorted(self.bag.counts.items()))
            self.get_logger().info(f'closed {self.bag.path}: {summary}')
        return super().destroy_node()


def main(args=None):
    """Run the recorder (``ros2 run vts_control vts_recorder --ros-args -p output:=BAG``)."""
    run_node(RecorderNode, args)


if __name__ == '__main__':
    main()
