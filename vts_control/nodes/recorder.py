"""
``vts_recorder``: record topics to a rosbag2 directory with MCAP storage.

Subscribes with ``raw=True`` (the exact CDR bytes) to the chosen topics — by default every
topic of the actuators' namespaces (``namespaces``; default: the recorder's own, ``/vts``
under ``vts up``) and ``/diagnostics``, discovered as they appear — with the publishers'
reliability, and writes them with the node clock's time (sim time in lock-step, where the
bring-up sets ``use_sim_time``). Counts per topic are logged when the bag is closed (on
SIGINT/SIGTERM or node destruction); its callbacks are guarded (:mod:`.guard`), so a problem
is a line on ``~/status`` and the recording goes on. ``max_bag_size`` (bytes) and
``max_bag_duration`` (s) split the bag into several MCAP files, as ``ros2 bag record -b/-d``.
"""

import importlib

from rclpy.clock import Clock, ClockType
from rclpy.node import Node
from rclpy.qos import QoSProfile, ReliabilityPolicy
from vts_control.bag.writer import BagWriter
from vts_control.nodes import topics
from vts_control.nodes.guard import CallbackGuard
from vts_control.nodes.ros_params import declare
from vts_control.nodes.runner import run_node
from vts_control.nodes.topics import normalize_namespace

#: s a stopping recorder has to write the end of its bag before its process is ended
CLOSE_GRACE_S = 60.0

IGNORED = ('/rosout', '/parameter_events')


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
                                   'topic of the namespaces and /diagnostics)'))
        self.topics = [t for t in self.topics if t]
        namespaces = [normalize_namespace(n) for n in declare(
            self, 'namespaces', [''], 'record every topic of these namespaces ([""]: the '
            "recorder's own)") if n] or [self.get_namespace()]
        self.prefixes = tuple(n.rstrip('/') + '/' for n in namespaces) + (topics.DIAGNOSTICS,)
        self.report_every = int(declare(self, 'report_every', 0,
                                        'log the total every N messages (0: never)'))
        self.total = 0
        limits = {name: declare(self, name, 0.0, f'{text} (0: no splitting)')
                  for name, text in (('max_bag_size', 'split the bag past this size [bytes]'),
                                     ('max_bag_duration', 'split the bag past this span [s]'))}
        for name, value in limits.items():
            if not 0.0 <= value < 1e15:
                raise ValueError(f'parameter {name} = {value!r}: allowed range is [0, 1e15) '
                                 f'(0: no splitting)')
        self.bag = BagWriter(output, max_bytes=limits['max_bag_size'],
                             max_duration_ns=limits['max_bag_duration'] * 1e9)
        self.guard = CallbackGuard(self)    # after every refusal: it creates ~/status
        self.subscriptions_ = {}
        self.unrecordable = set()       # topics whose type does not import here (said once)
        self.discover()
        self.create_timer(0.2, self.guard.wrap(self.discover, 'topic discovery'),
                          clock=Clock(clock_type=ClockType.STEADY_TIME))

    def wanted(self, topic):
        """Tell whether ``topic`` is to be recorded."""
        if self.topics:
            return topic in self.topics
        return (topic.startswith(self.prefixes) and not topic.startswith(IGNORED)
                and not topic.startswith(self.get_fully_qualified_name() + '/'))

    def discover(self):
        """Subscribe to every wanted topic that has a publisher and is not recorded yet."""
        for topic, types in self.get_topic_names_and_types():
            if (topic in self.subscriptions_ or topic in self.unrecordable
                    or not self.wanted(topic) or not types):
                continue
            try:
                msg_type = message_class(types[0])
            except (ImportError, AttributeError, ValueError) as error:
                self.unrecordable.add(topic)
                self.guard.report(f'not recording {topic}: its type {types[0]} does not import '
                                  f'here ({type(error).__name__}: {error})')
                continue
            publishers = self.get_publishers_info_by_topic(topic)
            if not publishers:
                continue
            best_effort = any(p.qos_profile.reliability == ReliabilityPolicy.BEST_EFFORT
                              for p in publishers)
            reliability = (ReliabilityPolicy.BEST_EFFORT if best_effort else
                           ReliabilityPolicy.RELIABLE)
            qos = QoSProfile(depth=topics.RECORDED_DEPTH, reliability=reliability)
            self.bag.add_topic(topic, types[0])
            self.subscriptions_[topic] = self.create_subscription(
                msg_type, topic, self.guard.wrap(
                    lambda data, topic=topic: self.record(topic, data), f'recording {topic}'),
                qos, raw=True)

    def caught_up(self):
        """Tell whether every wanted topic with publishers is subscribed and matched to all."""
        self.discover()
        for topic, types in self.get_topic_names_and_types():
            if not types or not self.wanted(topic):
                continue
            count = self.count_publishers(topic)
            subscription = self.subscriptions_.get(topic)
            if count and (subscription is None or subscription.get_publisher_count() < count):
                return False
        return True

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
        self.guard.close()
        return super().destroy_node()


def main(args=None):
    """Run the recorder (``ros2 run vts_control vts_recorder --ros-args -p output:=BAG``)."""
    run_node(RecorderNode, args, exit_grace=CLOSE_GRACE_S)


if __name__ == '__main__':
    main()
