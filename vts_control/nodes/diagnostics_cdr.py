"""
``diagnostic_msgs/DiagnosticArray`` as CDR bytes, built and read in plain Python.

rclpy builds a DiagnosticArray of 30 key-values and converts it to C in one call that holds
the GIL throughout: 0.3 ms at the median, up to 1.5 ms (measured), and once a second in
every node. In a composed graph that call runs beside the simulator's tick thread, which
then waits for the GIL; so do the conversions of the messages ``vts up``'s monitor takes.
Plain Python gives the GIL up every switch interval (0.1 ms on the 1 kHz path,
:func:`~vts_control.nodes.scheduling.short_gil_switch`). The bytes are ordinary CDR
(XCDR1, as :mod:`.cdr`): every other reader takes them as the usual message.

Layout after the 4-byte encapsulation header (primitives aligned to their size):
header.stamp (int32 sec, uint32 nanosec), header.frame_id (string), status (uint32 count,
then each: level (byte), name, message, hardware_id (strings), values (uint32 count, then
key and value strings)). A string is a uint32 length with the NUL, the bytes, the NUL.
"""

import struct
from typing import Dict, NamedTuple, Tuple

from vts_control.nodes.cdr import CdrError, LITTLE_ENDIAN_HEADER, NANOSECONDS, padding

LEVELS = {'OK': 0, 'WARN': 1, 'ERROR': 2, 'STALE': 3}
LEVEL_NAMES = {value: name for name, value in LEVELS.items()}


class StatusData(NamedTuple):
    """One decoded DiagnosticStatus (level as its name, values as a dict)."""

    level: str
    name: str
    message: str
    hardware_id: str
    values: Dict[str, str]


class _Writer:
    """Appends CDR primitives to a bytearray, aligned from the body's start."""

    def __init__(self):
        self.body = bytearray()

    def align(self, size):
        self.body += b'\0' * padding(len(self.body), size)

    def uint32(self, value):
        self.align(4)
        self.body += struct.pack('<I', value)

    def string(self, text):
        data = str(text).encode('utf-8', 'replace') + b'\0'
        self.uint32(len(data))
        self.body += data


def encode_diagnostics(stamp_ns, statuses):
    """
    Return a serialized DiagnosticArray (bytes for ``Publisher.publish``).

    ``statuses``: StatusData (or tuples of the same fields), each level by its name.
    """
    writer = _Writer()
    sec, nanosec = divmod(int(stamp_ns), NANOSECONDS)
    writer.body += struct.pack('<iI', sec, nanosec)
    writer.string('')
    writer.uint32(len(statuses))
    for level, name, message, hardware_id, values in statuses:
        writer.body.append(LEVELS[level])
        for text in (name, message, hardware_id):
            writer.string(text)
        writer.uint32(len(values))
        for key, value in values.items():
            writer.string(key)
            writer.string(value)
    return LITTLE_ENDIAN_HEADER + bytes(writer.body)


class _Reader:
    """Reads CDR primitives of one byte order; raises CdrError past the end."""

    def __init__(self, data):
        if len(data) < 4 or data[0] != 0 or data[1] not in (0, 1):
            raise CdrError(f'encapsulation header {bytes(data[:4])!r}: not CDR')
        self.data, self.offset = memoryview(data)[4:], 0
        self.order = '<' if data[1] == 1 else '>'

    def take(self, size, what):
        if self.offset + size > len(self.data):
            raise CdrError(f'{what} at byte {self.offset} runs past the end ({len(self.data)})')
        chunk = self.data[self.offset:self.offset + size]
        self.offset += size
        return chunk

    def uint32(self, what):
        self.offset += padding(self.offset, 4)
        return struct.unpack(self.order + 'I', self.take(4, what))[0]

    def string(self, what):
        length = self.uint32(what)
        data = bytes(self.take(length, what))
        if not length or data[-1] != 0:
            raise CdrError(f'{what} at byte {self.offset - length}: no terminating NUL')
        return data[:-1].decode('utf-8', 'replace')


def decode_diagnostics(data) -> Tuple[int, Tuple[StatusData, ...]]:
    """Return (stamp ns, statuses) of a serialized DiagnosticArray; CdrError if malformed."""
    reader = _Reader(data)
    sec, nanosec = struct.unpack(reader.order + 'iI', reader.take(8, 'header.stamp'))
    reader.string('header.frame_id')
    statuses = []
    for _ in range(reader.uint32('status count')):
        level = reader.take(1, 'status.level')[0]
        name, message, hardware_id = (reader.string(f'status.{field}')
                                      for field in ('name', 'message', 'hardware_id'))
        values = {}
        for _ in range(reader.uint32('values count')):
            key = reader.string('key')
            values[key] = reader.string('value')
        statuses.append(StatusData(LEVEL_NAMES.get(level, str(level)), name, message,
                                   hardware_id, values))
    return sec * NANOSECONDS + nanosec, tuple(statuses)
