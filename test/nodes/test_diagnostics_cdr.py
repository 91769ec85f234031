"""The DiagnosticArray codec against rclpy's own serialization (no ROS graph)."""

from builtin_interfaces.msg import Time
from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus, KeyValue
from hypothesis import given, settings, strategies as st
import pytest
from rclpy.serialization import deserialize_message, serialize_message
from std_msgs.msg import Header
from vts_control.nodes.cdr import CdrError
from vts_control.nodes.diagnostics_cdr import (
    decode_diagnostics, encode_diagnostics, LEVELS, StatusData)

TEXT = st.text(st.characters(blacklist_categories=('Cs',), blacklist_characters='\0'),
               max_size=12)
STATUSES = st.lists(st.builds(StatusData, st.sampled_from(sorted(LEVELS)), TEXT, TEXT, TEXT,
                              st.dictionaries(TEXT, TEXT, max_size=6)), max_size=4)
STAMPS = st.integers(0, 2 ** 31 * 10 ** 9 - 1)


def _level(name):
    return LEVELS[name].to_bytes(1, 'little')      # an int here gives rclpy garbage


def _message(stamp_ns, statuses):
    return DiagnosticArray(
        header=Header(stamp=Time(sec=stamp_ns // 10 ** 9, nanosec=stamp_ns % 10 ** 9)),
        status=[DiagnosticStatus(level=_level(s.level), name=s.name, message=s.message,
                                 hardware_id=s.hardware_id,
                                 values=[KeyValue(key=k, value=v) for k, v in s.values.items()])
                for s in statuses])


@settings(max_examples=300, deadline=None)
@given(STAMPS, STATUSES)
def test_encoded_bytes_read_back_by_rclpy(stamp_ns, statuses):
    msg = deserialize_message(encode_diagnostics(stamp_ns, statuses), DiagnosticArray)
    assert msg.header.stamp.sec * 10 ** 9 + msg.header.stamp.nanosec == stamp_ns
    assert [(s.level, s.name, s.message, s.hardware_id, {kv.key: kv.value for kv in s.values})
            for s in msg.status] == [
        (_level(s.level), s.name, s.message, s.hardware_id, s.values)
        for s in statuses]


@settings(max_examples=300, deadline=None)
@given(STAMPS, STATUSES)
def test_rclpy_bytes_decoded(stamp_ns, statuses):
    # rclpy leaves its padding bytes as they were in memory: the same fields, not bytes
    data = serialize_message(_message(stamp_ns, statuses))
    assert decode_diagnostics(data) == (stamp_ns, tuple(statuses))
    assert decode_diagnostics(encode_diagnostics(stamp_ns, statuses)) == (stamp_ns,
                                                                          tuple(statuses))


@settings(max_examples=500, deadline=None)
@given(st.binary(max_size=200))
def test_any_bytes_decode_or_say_where_they_broke(data):
    try:
        decode_diagnostics(data)
    except CdrError as error:
        assert str(error)


def test_a_truncated_message_is_refused_with_the_place():
    data = encode_diagnostics(5, [StatusData('WARN', '/vts/sim', 'late', '/vts', {'a': 'b'})])
    with pytest.raises(CdrError, match='runs past the end'):
        decode_diagnostics(data[:-3])
