"""
``/rosout`` lines of a composed real-time graph, written by its DDS outbox.

rcl publishes a node's log line on ``/rosout`` inside the log call, and rclpy holds the GIL
through it: a write that waits on the participant's send-resources mutex while a process
without the project's profile joins (up to a third of a second, docs/realtime.md,
Transports) would hold the composed graph's 1 kHz tick all that time, as the tick's own
writes did before they left by the outbox (:mod:`.dds_outbox`). So on a composed real-time
graph the nodes are made without rcl's rosout (``enable_rosout=False``,
:mod:`vts_control.bringup.composed`), and each line their status outbox logs
(:mod:`.status_outbox`) goes to ``/rosout`` as the ``rcl_interfaces/Log`` rcl would have
written, with rcl's QoS, by the outbox. What rclpy itself logs for those nodes, and the few
lines logged past the guard at start and stop, reach the console only.
"""

import time

from rcl_interfaces.msg import Log
from rclpy.duration import Duration
from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy
from vts_control.nodes.fast_path import FastPath
from vts_control.nodes.messages import stamp_from_ns

#: rcl's rcl_qos_profile_rosout_default
ROSOUT_QOS = QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=1000,
                        reliability=ReliabilityPolicy.RELIABLE,
                        durability=DurabilityPolicy.TRANSIENT_LOCAL,
                        lifespan=Duration(seconds=10))


class RosoutWriter:
    """Writes a node's log lines on ``/rosout`` by the process's DDS outbox."""

    @classmethod
    def of(cls, node):
        """
        Return a writer for ``node`` if it runs in a composed real-time graph, else None.

        The composed bring-up makes every node of a real-time graph without rcl's rosout; a
        node with a status outbox added beside them must be made so too, or its lines
        reach ``/rosout`` twice.
        """
        return cls(node) if FastPath.outbox_of(node) is not None else None

    def __init__(self, node):
        """Create ``node``'s ``/rosout`` publisher (the node was made without rcl's)."""
        self.node, self.name = node, node.get_logger().name
        self.publisher = node.create_publisher(Log, '/rosout', ROSOUT_QOS)

    def write(self, severity, text, location):
        """
        Write one line of ``severity`` (a LoggingSeverity: the Log levels are the same).

        ``location``: (file, function, line) of the line, as its console log names them.
        """
        file, function, number = location
        line = Log(level=int(severity), name=self.name, msg=text, file=file,
                   function=function, line=number)
        line.stamp = stamp_from_ns(time.time_ns())      # rcl stamps with the system clock
        FastPath.publish(self.node, self.publisher, line)
