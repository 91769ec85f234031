"""
A rosbag2 writer (metadata.yaml + MCAP, ``ros2`` profile, ``cdr``, ``ros2msg`` schemas).

Thin layer over ``rosbags.rosbag2.Writer``: connections are added on first use with the
Jazzy type store's message definitions; messages are written as the exact CDR bytes received
(``raw=True`` subscriptions), so nothing is re-serialised. Never overwrites a bag.
"""

import os

from rosbags.rosbag2 import StoragePlugin, Writer
from rosbags.typesys import get_typestore, Stores
from vts_control.bag.errors import BagError


class BagWriter:
    """Write raw CDR messages of named topics into a new rosbag2 directory."""

    def __init__(self, path):
        """Create the bag at ``path``; refuse an existing path."""
        self.path = os.fspath(path)
        if os.path.exists(self.path):
            raise BagError(f'{self.path} already exists: the recorder never overwrites a bag; '
                           f'choose another output')
        self.typestore = get_typestore(Stores.ROS2_JAZZY)
        self.writer = Writer(self.path, version=9, storage_plugin=StoragePlugin.MCAP)
        self.writer.open()
        self.connections = {}
        self.counts = {}

    def add_topic(self, topic, msgtype):
        """Register ``topic`` with a ROS type name such as ``sensor_msgs/msg/JointState``."""
        if topic not in self.connections:
            self.connections[topic] = self.writer.add_connection(topic, msgtype,
                                                                 typestore=self.typestore)
            self.counts[topic] = 0

    def write(self, topic, timestamp_ns, data):
        """Write one message's CDR bytes at ``timestamp_ns``."""
        self.writer.write(self.connections[topic], int(timestamp_ns), bytes(data))
        self.counts[topic] += 1

    def close(self):
        """Finish the MCAP file and write metadata.yaml."""
        if self.writer is not None:
            self.writer.close()
            self.writer = None
