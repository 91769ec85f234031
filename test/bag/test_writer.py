"""The bag writer's splitting, through real files: rosbags, mcap and ``vts bag recover``."""

import shutil

from mcap.reader import make_reader
import pytest
from rosbags.highlevel import AnyReader
from rosbags.typesys import get_typestore, Stores
from vts_control.bag.errors import BagError
from vts_control.bag.recover import recover
from vts_control.bag.writer import BagWriter
from vts_control.nodes.cdr import decode_joint_state, JointStateEncoder
import yaml

TOPIC, TYPE = '/vts/joint_states', 'sensor_msgs/msg/JointState'
ENCODER = JointStateEncoder(['link', 'drive', 'bearing'])


def _write(writer, count, start=0):
    for k in range(start, start + count):
        stamp = k * 1_000_000
        writer.write(TOPIC, stamp, ENCODER.encode(stamp, [k * 1e-3] * 3, [0.0] * 3,
                                                  [0.0] * 3))


def _steps(bag):
    with AnyReader([bag], default_typestore=get_typestore(Stores.ROS2_JAZZY)) as reader:
        return [decode_joint_state(raw).stamp_ns // 1_000_000
                for _, _, raw in reader.messages()]


def test_split_by_duration_gives_one_bag_of_several_files(tmp_path):
    bag = tmp_path / 'run'
    writer = BagWriter(bag, max_duration_ns=1_000_000_000)
    writer.add_topic(TOPIC, TYPE)
    _write(writer, 3500)                                      # 3.5 s at 1 kHz
    writer.close()
    info = yaml.safe_load((bag / 'metadata.yaml').read_text())['rosbag2_bagfile_information']
    assert info['relative_file_paths'] == [f'run_{i}.mcap' for i in range(4)]
    assert [f['message_count'] for f in info['files']] == [1000, 1000, 1000, 500]
    assert info['message_count'] == 3500
    assert info['topics_with_message_count'][0]['message_count'] == 3500
    assert info['duration']['nanoseconds'] == 3499 * 1_000_000
    assert sorted(p.name for p in bag.iterdir()) == ['metadata.yaml'] + [
        f'run_{i}.mcap' for i in range(4)]
    assert _steps(bag) == list(range(3500))                   # every message, in order
    for path in bag.glob('*.mcap'):                           # each file valid on its own
        with open(path, 'rb') as stream:
            assert make_reader(stream).get_summary().statistics.message_count in (1000, 500)


def test_split_by_size(tmp_path):
    bag = tmp_path / 'run'
    writer = BagWriter(bag, max_bytes=300_000)
    writer.add_topic(TOPIC, TYPE)
    _write(writer, 10_000)                                    # ~1.3 MB of messages
    writer.close()
    files = sorted(bag.glob('*.mcap'))
    assert len(files) >= 3
    # the limit counts the message records written; the file adds MCAP's indexes
    sizes = [f.stat().st_size for f in files]
    assert all(300_000 <= size <= 2 * 300_000 for size in sizes[:-1]), sizes
    assert _steps(bag) == list(range(10_000))


def test_killed_split_bag_is_recovered(tmp_path):
    bag = tmp_path / 'run'
    writer = BagWriter(bag, max_duration_ns=1_000_000_000)
    writer.add_topic(TOPIC, TYPE)
    _write(writer, 2500)
    crashed = tmp_path / 'crashed'
    shutil.copytree(bag, crashed)           # as a kill -9 leaves it: the open part unfinished
    writer.close()
    assert not (crashed / 'metadata.yaml').exists()
    output, counts, _ = recover(crashed)
    # both finished parts, plus the complete chunks of the open one
    assert 2000 <= counts[TOPIC] <= 2500
    assert _steps(output) == list(range(counts[TOPIC]))


def test_negative_limits_are_refused(tmp_path):
    with pytest.raises(BagError, match='max_bytes = -1'):
        BagWriter(tmp_path / 'x', max_bytes=-1)
