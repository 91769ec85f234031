"""
Probed JointStates as light read-only views, decoded from their CDR bytes when read.

rclpy turns each message into Python objects as it arrives (about 25 us for a JointState,
against 3 us for :class:`~vts_control.nodes.cdr.JointStateDecoder`): a test probing the
1 kHz topics of a lock-step graph spent a tenth of its time there, on messages it mostly
never reads. A probe therefore takes JointStates raw and decodes one when a test reads it.
A view has what the tests read of a message: ``header.stamp.sec`` / ``.nanosec``,
``header.frame_id``, ``name``, ``position``, ``velocity``, ``effort``. Bytes this decoder
refuses are decoded by rclpy (which raises for bytes that are no JointState at all).
"""

from collections.abc import Sequence
from typing import NamedTuple, Tuple

from rclpy.serialization import deserialize_message
from sensor_msgs.msg import JointState
from vts_control.nodes.cdr import CdrError, JointStateDecoder, NANOSECONDS


class Stamp(NamedTuple):
    """``builtin_interfaces/Time``."""

    sec: int
    nanosec: int


class Header(NamedTuple):
    """``std_msgs/Header``."""

    stamp: Stamp
    frame_id: str


class JointStateView(NamedTuple):
    """The fields of one ``sensor_msgs/JointState``."""

    header: Header
    name: Tuple[str, ...]
    position: Tuple[float, ...]
    velocity: Tuple[float, ...]
    effort: Tuple[float, ...]


class LazyStates(Sequence):
    """The JointStates of one probe, in arrival order; each decoded once, when first read."""

    def __init__(self):
        """Start empty; :meth:`append` takes serialized messages."""
        self.raw, self.views, self.decoder = [], [], JointStateDecoder()

    def append(self, data):
        """Keep one serialized message."""
        self.raw.append(data)

    def __len__(self):
        """Return how many messages arrived."""
        return len(self.raw)

    def __getitem__(self, index):
        """Return the view (or list of views, for a slice) at ``index``."""
        if isinstance(index, slice):
            return [self[i] for i in range(*index.indices(len(self.raw)))]
        if index < 0:
            index += len(self.raw)
        if not 0 <= index < len(self.raw):
            raise IndexError(f'message {index} of {len(self.raw)}')
        views = self.views
        views.extend([None] * (len(self.raw) - len(views)))
        if views[index] is None:
            views[index] = self._decode(self.raw[index])
        return views[index]

    def _decode(self, data):
        try:
            state = self.decoder.decode(data)
        except CdrError:
            msg = deserialize_message(data, JointState)
            return JointStateView(Header(Stamp(msg.header.stamp.sec, msg.header.stamp.nanosec),
                                         msg.header.frame_id), tuple(msg.name),
                                  tuple(msg.position), tuple(msg.velocity), tuple(msg.effort))
        sec, nanosec = divmod(state.stamp_ns, NANOSECONDS)
        return JointStateView(Header(Stamp(sec, nanosec), state.frame_id), state.name,
                              state.position, state.velocity, state.effort)
