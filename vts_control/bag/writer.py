"""
A rosbag2 writer (metadata.yaml + MCAP, ``ros2`` profile, ``cdr``, ``ros2msg`` schemas).

Thin layer over ``rosbags.rosbag2.Writer``: connections are added on first use with the
Jazzy type store's message definitions; messages are written as the exact CDR bytes received
(``raw=True`` subscriptions), so nothing is re-serialised. Never overwrites a bag.

Splitting (as ``ros2 bag record -b/-d``): with ``max_bytes`` or ``max_duration_ns`` the bag
directory holds ``NAME_0.mcap``, ``NAME_1.mcap``, ... and one metadata.yaml listing them. Each
part is written by its own rosbags writer in ``NAME_i/`` and moved up when it is complete, so
a kill -9 leaves the complete parts valid and the open one for ``vts bag recover``.
"""

import os
from pathlib import Path
import shutil

from rosbags.rosbag2 import StoragePlugin, Writer
from rosbags.typesys import get_typestore, Stores
from vts_control.bag.errors import BagError
import yaml

# bytes of one message in MCAP beyond its data: the record header (opcode, length,
# channel, sequence, two times) and its message-index entry. The file lags behind (rosbags
# writes whole chunks), so the split size counts what was written, not the file's size.
MESSAGE_OVERHEAD = 31 + 16


class BagWriter:
    """Write raw CDR messages of named topics into a new rosbag2 directory."""

    def __init__(self, path, max_bytes=0, max_duration_ns=0):
        """Create the bag at ``path``; refuse an existing path; split past the limits (0: no)."""
        self.path = Path(os.fspath(path))
        if self.path.exists():
            raise BagError(f'{self.path} already exists: the recorder never overwrites a bag; '
                           f'choose another output')
        for name, value in (('max_bytes', max_bytes), ('max_duration_ns', max_duration_ns)):
            if value < 0:
                raise BagError(f'{name} = {value}: must be >= 0 (0: no splitting)')
        self.max_bytes, self.max_duration_ns = int(max_bytes), int(max_duration_ns)
        self.split = bool(self.max_bytes or self.max_duration_ns)
        self.typestore = get_typestore(Stores.ROS2_JAZZY)
        self.types = {}                 # topic -> message type, in order of first use
        self.counts = {}
        self.parts = []                 # metadata of the finished parts
        self.writer = None
        if self.split:
            self.path.mkdir(parents=True)
        self._open_part()

    @property
    def part_path(self):
        """Directory of the part being written (the bag itself when not splitting)."""
        return self.path / f'{self.path.name}_{len(self.parts)}' if self.split else self.path

    def _open_part(self):
        self.writer = Writer(self.part_path, version=9, storage_plugin=StoragePlugin.MCAP)
        self.writer.open()
        self.connections = {topic: self.writer.add_connection(topic, msgtype,
                                                              typestore=self.typestore)
                            for topic, msgtype in self.types.items()}
        self.part_start = None
        self.part_messages = 0
        self.part_bytes = 0

    def add_topic(self, topic, msgtype):
        """Register ``topic`` with a ROS type name such as ``sensor_msgs/msg/JointState``."""
        if topic not in self.types:
            self.types[topic] = msgtype
            self.connections[topic] = self.writer.add_connection(topic, msgtype,
                                                                 typestore=self.typestore)
            self.counts[topic] = 0

    def write(self, topic, timestamp_ns, data):
        """Write one message's CDR bytes at ``timestamp_ns``."""
        timestamp_ns = int(timestamp_ns)
        if self.split and self.part_messages and self._part_full(timestamp_ns):
            self._finish_part()
            self._open_part()
        if self.part_start is None:
            self.part_start = timestamp_ns
        self.writer.write(self.connections[topic], timestamp_ns, bytes(data))
        self.counts[topic] += 1
        self.part_messages += 1
        self.part_bytes += len(data) + MESSAGE_OVERHEAD

    def _part_full(self, timestamp_ns):
        if self.max_duration_ns and timestamp_ns - self.part_start >= self.max_duration_ns:
            return True
        return bool(self.max_bytes) and self.part_bytes >= self.max_bytes

    def _finish_part(self):
        """Close the part, move its MCAP file up, keep its metadata for the bag's."""
        self.writer.close()
        self.writer = None
        if not self.split:
            return
        part = self.part_path
        with open(part / 'metadata.yaml', encoding='utf-8') as stream:
            info = yaml.safe_load(stream)['rosbag2_bagfile_information']
        name = f'{part.name}.mcap'
        (part / info['relative_file_paths'][0]).replace(self.path / name)
        shutil.rmtree(part)
        info['files'][0]['path'] = name
        self.parts.append(info)

    def close(self):
        """Finish the MCAP file(s) and write metadata.yaml."""
        if self.writer is None:
            return
        self._finish_part()
        if self.split:
            _write_metadata(self.path / 'metadata.yaml', self.parts)


def _write_metadata(path, parts):
    """Write one rosbag2 metadata.yaml for the finished ``parts`` (their own metadata)."""
    parts = [p for p in parts if p['message_count']] or parts[:1]
    starts = [p['starting_time']['nanoseconds_since_epoch'] for p in parts]
    ends = [s + p['duration']['nanoseconds'] for s, p in zip(starts, parts)]
    topics = {}
    for part in parts:
        for entry in part['topics_with_message_count']:
            name = entry['topic_metadata']['name']
            if name in topics:
                topics[name]['message_count'] += entry['message_count']
            else:
                topics[name] = dict(entry)
    info = dict(parts[0])
    info.update({
        'relative_file_paths': [p['files'][0]['path'] for p in parts],
        'files': [p['files'][0] for p in parts],
        'starting_time': {'nanoseconds_since_epoch': min(starts)},
        'duration': {'nanoseconds': max(ends) - min(starts)},
        'message_count': sum(p['message_count'] for p in parts),
        'topics_with_message_count': list(topics.values()),
    })
    temporary = path.with_suffix('.yaml.tmp')
    with open(temporary, 'w', encoding='utf-8') as stream:
        yaml.safe_dump({'rosbag2_bagfile_information': info}, stream, sort_keys=False)
    temporary.replace(path)
