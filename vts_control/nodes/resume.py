"""
The command a restarted link controller continues: a file ``vts up`` writes before the start.

A resent command would reach the new process some time after its first state, by which time
it has started to continue the measured motion on its own (in a motion of several tones one
fitted tone drifts from the motion within milliseconds). Handed over as a file named by the
``resume_file`` parameter, the command is there at the first state, and a link still on it
rejoins it (:func:`vts_control.core.entry_pieces.rejoin`). The file holds the command topic
(relative name) on its first line, then the serialized (CDR) message: the ``~/accepted`` echo
of a multisine document or stop, or the ``~/accepted_trajectory`` echo of a sampled
trajectory, both with absolute start times.
"""

from rclpy.serialization import serialize_message
from vts_control.nodes import topics

TOPICS = (topics.MULTISINE, topics.TRAJECTORY)
#: the key of the ``~/accepted`` echo that says no command runs: a fault, a reset, new
#: states (a controller restarted after one comes back holding)
HOLD = 'hold'
MAX_RESUME_BYTES = 8 << 20


class ResumeError(ValueError):
    """A resume file that cannot be read, or that holds no command."""


def write_resume(path, topic, message):
    """
    Write ``message`` (a command on ``topic``) to ``path`` for :func:`read_resume`.

    ``message`` is a message or its serialized (CDR) bytes.
    """
    if topic not in TOPICS:
        raise ResumeError(f'topic {topic!r} is not a command topic ({", ".join(TOPICS)})')
    data = message if isinstance(message, bytes) else serialize_message(message)
    with open(path, 'wb') as stream:
        stream.write(topic.encode() + b'\n' + data)


def read_resume(path):
    """Return (topic, serialized message) of a resume file; raise :class:`ResumeError`."""
    try:
        with open(path, 'rb') as stream:
            data = stream.read(MAX_RESUME_BYTES + 1)
    except OSError as error:
        raise ResumeError(f'cannot read {path!r} ({error.strerror})') from None
    if len(data) > MAX_RESUME_BYTES:
        raise ResumeError(f'{path!r} is over {MAX_RESUME_BYTES} bytes')
    topic, _, message = data.partition(b'\n')
    name = topic.decode('utf-8', 'replace')
    if name not in TOPICS:
        raise ResumeError(f'{path!r} names {name[:60]!r}, not a command topic '
                          f'({", ".join(TOPICS)})')
    return name, message
