"""
Read the graph's topics from a rosbag2 bag (rosbags AnyReader) into numpy arrays.

A bag may hold several actuators, each in its namespace (``/vts``, ``/a``, ...):
:func:`actuators_in` lists them (every namespace with a ``joint_states`` topic) and
:func:`read_joint_topics` reads one, keyed by the relative topic names of
:mod:`vts_control.nodes.topics` (``joint_states``, ``motor_state``, ...).
"""

import os
from pathlib import Path

import numpy as np
from rosbags.highlevel import AnyReader
from rosbags.typesys import get_typestore, Stores
from vts_control.bag.errors import BagError
from vts_control.nodes import topics

JOINT_STATE = 'sensor_msgs/msg/JointState'
NEEDED = {topics.JOINT_STATES: JOINT_STATE}
OPTIONAL = {name: JOINT_STATE for name in (topics.MOTOR_STATE, topics.GROUND_TRUTH,
                                           topics.STIFFNESS_STATE, topics.DOMINANT_TONE,
                                           topics.LINK_REFERENCE, topics.DRIVE_COMMAND)}


def _stamp(msg):
    return msg.header.stamp.sec + msg.header.stamp.nanosec * 1e-9


def open_bag(path):
    """Return (path, an opened AnyReader to close) or raise :class:`BagError` saying what to do."""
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
    return path, reader


def actuators_in(path):
    """Return the namespaces of the actuators recorded in the bag (sorted)."""
    path, reader = open_bag(path)
    try:
        suffix = '/' + topics.JOINT_STATES
        return sorted(c.topic[:-len(suffix)] or '/' for c in reader.connections
                      if c.topic.endswith(suffix))
    finally:
        reader.close()


def read_joint_topics(path, namespace=topics.DEFAULT_NAMESPACE):
    """
    Return {relative topic: (time s, names, position, velocity, effort)} of one actuator.

    Times are the messages' header stamps. Raises :class:`BagError` with what to do when the
    bag is missing, unreadable, lacks the actuator's ``joint_states`` or has a topic of the
    wrong type.
    """
    path, reader = open_bag(path)
    wanted_topics = {topics.resolve(namespace, name): (name, msgtype)
                     for name, msgtype in {**NEEDED, **OPTIONAL}.items()}
    try:
        types = {c.topic: c.msgtype for c in reader.connections}
        for topic, (_, msgtype) in wanted_topics.items():
            if topic in types and types[topic] != msgtype:
                raise BagError(f'{path}: {topic} has type {types[topic]}, expected {msgtype}')
        needed = topics.resolve(namespace, topics.JOINT_STATES)
        if needed not in types:
            found = ', '.join(actuators_in(path)) or 'none'
            raise BagError(f'{path}: topic {needed} is missing (actuators in the bag: '
                           f'{found}); record it (vts_recorder records every topic of its '
                           f'namespace by default)')
        wanted = [c for c in reader.connections if c.topic in wanted_topics]
        data = {wanted_topics[c.topic][0]: ([], [], [], []) for c in wanted}
        names = {}
        try:
            for connection, _, raw in reader.messages(connections=wanted):
                msg = reader.deserialize(raw, connection.msgtype)
                key = wanted_topics[connection.topic][0]
                t, p, v, e = data[key]
                t.append(_stamp(msg))
                p.append(np.asarray(msg.position, dtype=float))
                v.append(np.asarray(msg.velocity, dtype=float))
                e.append(np.asarray(msg.effort, dtype=float))
                names.setdefault(key, list(msg.name))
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
