"""Read the graph's topics from a rosbag2 bag (rosbags AnyReader) into numpy arrays."""

import os
from pathlib import Path

import numpy as np
from rosbags.highlevel import AnyReader
from rosbags.typesys import get_typestore, Stores
from vts_control.bag.errors import BagError

NEEDED = {'/vts/joint_states': 'sensor_msgs/msg/JointState'}
OPTIONAL = {'/vts/motor_state': 'sensor_msgs/msg/JointState',
            '/vts/ground_truth': 'sensor_msgs/msg/JointState',
            '/vts/stiffness/state': 'sensor_msgs/msg/JointState',
            '/vts/dominant_tone': 'sensor_msgs/msg/JointState',
            '/vts/link_reference': 'sensor_msgs/msg/JointState'}


def _stamp(msg):
    return msg.header.stamp.sec + msg.header.stamp.nanosec * 1e-9


def read_joint_topics(path):
    """
    Return {topic: (time s, names, position, velocity, effort)} for the graph's topics.

    Times are the messages' header stamps. Raises :class:`BagError` with what to do when the
    bag is missing, unreadable, lacks ``/vts/joint_states`` or has a topic of the wrong type.
    """
    path = Path(os.fspath(path))
    if not path.exists():
        raise BagError(f'{path}: no such bag')
    if path.is_dir() and not any(path.iterdir()):
        raise BagError(f'{path}: the directory is empty, not a bag')
    if path.is_dir() and not (path / 'metadata.yaml').exists():
        raise BagError(f'{path}: no metadata.yaml; if the recorder was killed, run '
                       f'`vts bag recover {path}`')
    try:
        reader = AnyReader([path], default_typestore=get_typestore(Stores.ROS2_JAZZY))
        reader.open()
    except Exception as error:   # rosbags raises several types for corrupt input
        if 'hash mismatch' in str(error):
            raise BagError(f'{path}: cannot be read ({error}): a message definition in the '
                           f'bag does not match its type hash (a bag from another ROS '
                           f'distribution, or an edited metadata.yaml)') from None
        raise BagError(f'{path}: cannot be read ({type(error).__name__}: {error}); if it was '
                       f'cut short, run `vts bag recover {path}`') from None
    try:
        types = {c.topic: c.msgtype for c in reader.connections}
        for topic, msgtype in {**NEEDED, **OPTIONAL}.items():
            if topic in types and types[topic] != msgtype:
                raise BagError(f'{path}: {topic} has type {types[topic]}, expected {msgtype}')
        missing = [t for t in NEEDED if t not in types]
        if missing:
            raise BagError(f'{path}: topic {missing[0]} is missing; record it (vts_recorder '
                           f'records every /vts/* topic by default)')
        wanted = [c for c in reader.connections if c.topic in {**NEEDED, **OPTIONAL}]
        data = {c.topic: ([], [], [], []) for c in wanted}
        names = {}
        try:
            for connection, _, raw in reader.messages(connections=wanted):
                msg = reader.deserialize(raw, connection.msgtype)
                t, p, v, e = data[connection.topic]
                t.append(_stamp(msg))
                p.append(np.asarray(msg.position, dtype=float))
                v.append(np.asarray(msg.velocity, dtype=float))
                e.append(np.asarray(msg.effort, dtype=float))
                names.setdefault(connection.topic, list(msg.name))
        except BagError:
            raise
        except Exception as error:
            raise BagError(f'{path}: a message cannot be read ({error}); run '
                           f'`vts bag recover {path}`') from None
    finally:
        reader.close()
    result = {}
    for topic, (t, p, v, e) in data.items():
        if t:
            result[topic] = (np.array(t), names[topic], _stack(p), _stack(v), _stack(e))
    return result


def _stack(rows):
    width = max((row.size for row in rows), default=0)
    out = np.full((len(rows), width), np.nan)
    for i, row in enumerate(rows):
        out[i, :row.size] = row
    return out
