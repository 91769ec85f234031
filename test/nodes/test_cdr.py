"""The CDR codec of the 1 kHz topics against rclpy's own serialization (no ROS graph)."""

import math

from builtin_interfaces.msg import Time
from hypothesis import given, settings, strategies as st
import pytest
from rclpy.serialization import deserialize_message, serialize_message
from rosgraph_msgs.msg import Clock
from sensor_msgs.msg import JointState
from vts_control.nodes.cdr import (
    CdrError, decode_joint_state, encode_clock, JointStateDecoder, JointStateEncoder)

NAMES = st.lists(st.text(st.characters(blacklist_categories=('Cs',), blacklist_characters='\0'),
                         max_size=8), max_size=5)
FLOATS = st.floats(allow_nan=False, width=64)
ARRAYS = st.lists(FLOATS, max_size=6)
STAMPS = st.integers(0, 2 ** 31 * 10 ** 9 - 1)


def _message(stamp_ns, names, position, velocity, effort, frame_id=''):
    msg = JointState(name=names, position=position, velocity=velocity, effort=effort)
    msg.header.stamp = Time(sec=stamp_ns // 10 ** 9, nanosec=stamp_ns % 10 ** 9)
    msg.header.frame_id = frame_id
    return msg


@settings(max_examples=300, deadline=None)
@given(STAMPS, NAMES, ARRAYS, ARRAYS, ARRAYS, st.sampled_from(['', 'base', 'link_frame']))
def test_encoder_bytes_read_back_by_rclpy(stamp_ns, names, position, velocity, effort, frame):
    data = JointStateEncoder(names, frame).encode(stamp_ns, position, velocity, effort)
    msg = deserialize_message(data, JointState)
    assert msg.header.stamp.sec * 10 ** 9 + msg.header.stamp.nanosec == stamp_ns
    assert msg.header.frame_id == frame
    assert list(msg.name) == names
    assert (list(msg.position), list(msg.velocity), list(msg.effort)) == (
        position, velocity, effort)


@settings(max_examples=300, deadline=None)
@given(STAMPS, NAMES, ARRAYS, ARRAYS, ARRAYS)
def test_decoder_reads_rclpy_bytes(stamp_ns, names, position, velocity, effort):
    data = serialize_message(_message(stamp_ns, names, position, velocity, effort, 'f'))
    decoder = JointStateDecoder()
    for _ in range(2):                      # the second pass uses the decoder's cache
        state = decoder.decode(data)
        assert state.stamp_ns == stamp_ns and state.frame_id == 'f'
        assert list(state.name) == names
        assert (list(state.position), list(state.velocity), list(state.effort)) == (
            position, velocity, effort)


def test_decoder_cache_follows_changing_lengths():
    decoder = JointStateDecoder()
    encoder = JointStateEncoder(['link', 'drive'])
    for lengths in ((2, 2, 2), (2, 0, 1), (0, 0, 0), (2, 2, 2), (5, 1, 3)):
        arrays = [[float(i + 10 * k) for i in range(n)] for k, n in enumerate(lengths)]
        state = decoder.decode(encoder.encode(7, *arrays))
        assert [list(a) for a in (state.position, state.velocity, state.effort)] == arrays


def test_nan_survives():
    data = JointStateEncoder(['link']).encode(1, [math.nan], [], [])
    assert math.isnan(decode_joint_state(data).position[0])
    assert math.isnan(deserialize_message(data, JointState).position[0])


def test_clock_bytes():
    msg = deserialize_message(encode_clock(12 * 10 ** 9 + 345), Clock)
    assert (msg.clock.sec, msg.clock.nanosec) == (12, 345)


def test_truncated_or_foreign_bytes_raise_one_error():
    data = JointStateEncoder(['link', 'drive', 'bearing']).encode(5, [1.0] * 3, [2.0] * 3,
                                                                  [3.0] * 3)
    decoder = JointStateDecoder()
    decoder.decode(data)
    for cut in range(len(data)):
        with pytest.raises(CdrError):
            decoder.decode(data[:cut])
    with pytest.raises(CdrError, match='not a CDR JointState'):
        decoder.decode(b'\x07\x07' + data[2:])


def test_a_plan_point_a_hair_under_a_second_carries_into_the_seconds():
    # floor for the seconds and the rounded rest for the nanoseconds gave (0, 1e9)
    from rclpy.serialization import deserialize_message
    from trajectory_msgs.msg import JointTrajectory
    from vts_control.nodes.plan_cdr import encode_plan
    msg = deserialize_message(encode_plan(0, [0.0, 0.9999999999, 1.5], [0.0, 0.1, 0.2]),
                              JointTrajectory)
    assert [(p.time_from_start.sec, p.time_from_start.nanosec) for p in msg.points] == [
        (0, 0), (1, 0), (1, 500_000_000)]
