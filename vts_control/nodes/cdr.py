"""
``sensor_msgs/JointState`` (and ``rosgraph_msgs/Clock``) as CDR bytes, for the 1 kHz topics.

rclpy converts every message between Python objects and C structures on both ends; for a
JointState that costs about 55 us per hop, against about 19 us for the same hop with the
serialized bytes (publisher given ``bytes``, subscriber created with ``raw=True``; measured
with ``python bench/bench_sim.py``). The hot topics therefore go through this codec. The
bytes are ordinary CDR (XCDR1, the encoding of rmw_fastrtps and rosbag2): any other node,
``ros2 topic echo`` or the recorder reads them as the usual message.

Layout (offsets counted after the 4-byte encapsulation header, primitives aligned to their
size): header.stamp (int32 sec, uint32 nanosec), header.frame_id (string: uint32 length
with the NUL, bytes, NUL), name (uint32 count, strings), then position, velocity, effort
(uint32 count, float64 values).
"""

import struct
from typing import NamedTuple, Tuple

NANOSECONDS = 1_000_000_000
LITTLE_ENDIAN_HEADER = b'\x00\x01\x00\x00'


def encode_clock(stamp_ns):
    """Return a serialized ``rosgraph_msgs/Clock`` for an integer time in ns."""
    return LITTLE_ENDIAN_HEADER + struct.pack('<iI', *divmod(int(stamp_ns), NANOSECONDS))


class JointStateData(NamedTuple):
    """The decoded fields of one JointState (stamp in integer ns)."""

    stamp_ns: int
    name: Tuple[str, ...]
    position: Tuple[float, ...]
    velocity: Tuple[float, ...]
    effort: Tuple[float, ...]
    frame_id: str = ''


class CdrError(ValueError):
    """Bytes that are not a CDR JointState; the message says where it broke."""


def padding(offset, size):
    """Return the bytes that align ``offset`` to ``size``."""
    return (-offset) % size


def _sequence_layout(offset, count):
    """
    Struct text of one float64 sequence at body ``offset``; return it and the offset after.

    The uint32 length is aligned to 4, the values (if any) to 8.
    """
    pad = padding(offset, 4)
    text, offset = f'{pad}xI', offset + pad + 4
    if count:
        pad = padding(offset, 8)
        text, offset = text + f'{pad}x{count}d', offset + pad + 8 * count
    return text, offset


def _string(text):
    data = text.encode() + b'\0'
    return struct.pack('<I', len(data)) + data


class JointStateEncoder:
    """
    Encode JointStates with fixed ``names`` (and ``frame_id``) fast: one ``struct.pack``.

    The part after the stamp only depends on the names, so it is built once; the formats
    for each combination of array lengths are compiled once and cached.
    """

    def __init__(self, names, frame_id=''):
        """Prepare the constant part for ``names``."""
        self.names = tuple(names)
        prefix = _string(frame_id)
        offset = 8 + len(prefix)
        prefix += b'\0' * padding(offset, 4) + struct.pack('<I', len(self.names))
        for name in self.names:
            offset = 8 + len(prefix)
            prefix += b'\0' * padding(offset, 4) + _string(name)
        self.prefix = prefix
        self.formats = {}

    def _format(self, lengths):
        offset = 8 + len(self.prefix)
        layout = f'<iI{len(self.prefix)}s'
        for count in lengths:
            text, offset = _sequence_layout(offset, count)
            layout += text
        return struct.Struct(layout)

    def encode(self, stamp_ns, position=(), velocity=(), effort=()):
        """Return the serialized message (bytes for ``Publisher.publish``)."""
        lengths = (len(position), len(velocity), len(effort))
        layout = self.formats.get(lengths)
        if layout is None:
            layout = self.formats[lengths] = self._format(lengths)
        sec, nanosec = divmod(int(stamp_ns), NANOSECONDS)
        return LITTLE_ENDIAN_HEADER + layout.pack(
            sec, nanosec, self.prefix, lengths[0], *position, lengths[1], *velocity,
            lengths[2], *effort)


class JointStateDecoder:
    """
    Decode serialized JointStates (either byte order); raise :class:`CdrError` if malformed.

    A topic's messages carry the same names every time: the bytes of the last frame_id and
    name list are kept, and when the next message starts with them only the stamp and the
    arrays are unpacked.
    """

    def __init__(self):
        """Start with an empty cache."""
        self.known = (None, None, 0)       # (frame_id + names bytes, JointState fields, end)
        self.layout = (None, None, None)   # (order, end, counts) of the arrays' Struct
        self.arrays = None

    def _arrays(self, data, order, end):
        """Unpack position, velocity, effort starting at ``end`` (one Struct when cached)."""
        key, layout = self.layout, self.arrays
        if key[0] != order or key[1] != end or layout.size + end > len(data) or (
                _counts(layout.unpack_from(data, end), key[2]) != key[2]):
            counts, text, offset = [], order, end - 4
            for _ in range(3):
                (count,) = struct.unpack_from(order + 'I', data, offset + 4 + padding(offset, 4))
                if 8 * count > len(data):
                    raise CdrError(f'a sequence of {count} float64 values does not fit in '
                                   f'the {len(data)}-byte JointState')
                part, offset = _sequence_layout(offset, count)
                text += part
                counts.append(count)
            key, layout = (order, end, tuple(counts)), struct.Struct(text)
            self.layout, self.arrays = key, layout
        values = layout.unpack_from(data, end)
        a, b = 1 + key[2][0], 2 + key[2][0] + key[2][1]
        return values[1:a], values[a + 1:b], values[b + 1:]

    def decode(self, data):
        """Return the :class:`JointStateData` of ``data`` (bytes of one message)."""
        if len(data) < 12 or data[0] != 0 or data[1] not in (0, 1):
            raise CdrError(f'not a CDR JointState: starts with {bytes(data[:4])!r}')
        order = '<' if data[1] == 1 else '>'
        try:
            sec, nanosec = struct.unpack_from(order + 'iI', data, 4)
            prefix, fields, end = self.known
            if prefix is None or data[12:end] != prefix or data[1] != fields[2]:
                frame_id, names, end = header_strings(data, order)
                self.known = prefix, fields, end = (bytes(data[12:end]),
                                                    (frame_id, names, data[1]), end)
            arrays = self._arrays(data, order, end)
        except struct.error as error:
            raise CdrError(f'truncated JointState ({len(data)} bytes): {error}') from None
        return JointStateData(sec * NANOSECONDS + nanosec, fields[1], *arrays, fields[0])


def _counts(values, counts):
    """Return the three sequence lengths found in ``values`` unpacked with ``counts``' layout."""
    return (values[0], values[1 + counts[0]], values[2 + counts[0] + counts[1]])


def header_strings(data, order):
    """
    Parse header.frame_id and the names after it; return (frame_id, names, end offset).

    The end offset counts from the start of ``data``. The same layout opens a
    JointTrajectory (header, joint_names).
    """
    offset = 8                            # counted after the encapsulation header

    def string():
        nonlocal offset
        offset += padding(offset, 4)
        (length,) = struct.unpack_from(order + 'I', data, offset + 4)
        start = offset + 8
        if length == 0 or start + length > len(data):
            raise CdrError(f'string of length {length} at byte {start} runs past the end '
                           f'of the {len(data)}-byte JointState')
        offset += 4 + length
        try:
            return bytes(data[start:start + length - 1]).decode()
        except UnicodeDecodeError as error:
            raise CdrError(f'string at byte {start} is not valid UTF-8: {error.reason} at '
                           f'character {error.start}') from None

    frame_id = string()
    offset += padding(offset, 4)
    (count,) = struct.unpack_from(order + 'I', data, offset + 4)
    if 5 * count > len(data):
        raise CdrError(f'{count} names do not fit in the {len(data)}-byte JointState')
    offset += 4
    names = tuple(string() for _ in range(count))
    return frame_id, names, offset + 4


def decode_joint_state(data):
    """Decode one serialized JointState without a cache (see :class:`JointStateDecoder`)."""
    return JointStateDecoder().decode(data)
