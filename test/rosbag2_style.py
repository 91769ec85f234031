"""
Rewrite a bag the way ``ros2 bag record -s mcap`` (rosbag2_storage_mcap, Jazzy) writes one.

rosbag2 is not on PyPI, so a bag recorded by ``ros2 bag record`` cannot be made here. This
helper reproduces the writer's documented choices (rosbag2_storage_mcap's mcap_storage.cpp)
so the readers are tested against them: file ``NAME_0.mcap``; profile ``ros2`` and a libmcap
library string; chunk CRCs off; optional zstd chunks (``--storage-preset-profile
zstd_fast``); channel metadata ``offered_qos_profiles`` (a YAML string) and
``topic_type_hash``; message sequence numbers and a publish time before the log time; a
``rosbag2`` metadata record with ``serialized_metadata``; metadata.yaml version 9 with
``ros_distro: jazzy``, QoS as a list, ``custom_data`` and ``bag_size``.
"""

from pathlib import Path

from mcap.reader import make_reader
from mcap.writer import CompressionType, Writer
import yaml

QOS = [{'history': 3, 'depth': 0, 'reliability': 1, 'durability': 2,
        'deadline': {'sec': 9223372036, 'nsec': 854775807},
        'lifespan': {'sec': 9223372036, 'nsec': 854775807}, 'liveliness': 1,
        'liveliness_lease_duration': {'sec': 9223372036, 'nsec': 854775807},
        'avoid_ros_namespace_conventions': False}]


def rewrite_like_ros2_bag_record(source, destination, compression='zstd'):
    """Copy every message of the bag directory ``source`` into ``destination``; return it."""
    destination = Path(destination)
    destination.mkdir()
    path = destination / f'{destination.name}_0.mcap'
    source_info = yaml.safe_load((Path(source) / 'metadata.yaml').read_text())
    hashes = {entry['topic_metadata']['name']: entry['topic_metadata']['type_description_hash']
              for entry in source_info['rosbag2_bagfile_information'][
                  'topics_with_message_count']}
    topics, start, end, total = {}, None, 0, 0
    with open(path, 'wb') as stream:
        writer = Writer(stream, chunk_size=768 * 1024, enable_crcs=False,
                        compression=(CompressionType.ZSTD if compression == 'zstd'
                                     else CompressionType.NONE))
        writer.start(profile='ros2', library='libmcap 1.4.0')
        schemas, channels = {}, {}
        for source_file in sorted(Path(source).glob('*.mcap')):
            with open(source_file, 'rb') as source_stream:
                for schema, channel, message in make_reader(source_stream).iter_messages():
                    if schema.name not in schemas:
                        schemas[schema.name] = writer.register_schema(
                            schema.name, 'ros2msg', schema.data)
                    if channel.topic not in channels:
                        channels[channel.topic] = writer.register_channel(
                            channel.topic, 'cdr', schemas[schema.name], {
                                'offered_qos_profiles': yaml.safe_dump(QOS),
                                'topic_type_hash': hashes[channel.topic]})
                        topics[channel.topic] = [schema.name, 0, hashes[channel.topic]]
                    topics[channel.topic][1] += 1
                    published = max(0, message.log_time - 150_000)
                    writer.add_message(channels[channel.topic], message.log_time,
                                       message.data, publish_time=published,
                                       sequence=topics[channel.topic][1])
                    start = message.log_time if start is None else min(start, message.log_time)
                    end, total = max(end, message.log_time), total + 1
        info = {
            'version': 9, 'storage_identifier': 'mcap',
            'duration': {'nanoseconds': end - start},
            'starting_time': {'nanoseconds_since_epoch': start}, 'message_count': total,
            'topics_with_message_count': [
                {'topic_metadata': {'name': name, 'type': kind, 'serialization_format': 'cdr',
                                    'offered_qos_profiles': QOS, 'type_description_hash': digest},
                 'message_count': count} for name, (kind, count, digest) in topics.items()],
            'compression_format': '', 'compression_mode': '',
            'relative_file_paths': [path.name],
            'files': [{'path': path.name, 'starting_time': {'nanoseconds_since_epoch': start},
                       'duration': {'nanoseconds': end - start}, 'message_count': total}],
            'custom_data': {}, 'ros_distro': 'jazzy'}
        writer.add_metadata('rosbag2', {'serialized_metadata': yaml.safe_dump(info)})
        writer.finish()
    info['bag_size'] = path.stat().st_size
    (destination / 'metadata.yaml').write_text(
        yaml.safe_dump({'rosbag2_bagfile_information': info}, sort_keys=False))
    return destination
