"""
No exception escapes a callback: the guard every node wraps its callbacks in.

rclpy's executors let an exception raised in a callback end the spin, and with it the node
(measured: a ZeroDivisionError in a subscription callback leaves ``spin_once``). Every
subscription, timer, service and parameter callback of this package goes through
:class:`CallbackGuard`: an unexpected exception is logged (throttled) with its type and
text, counted, and reported on the node's ``~/status``; the node keeps running on its last
good state. Messages are taken as bytes (``raw=True``), checked against a size limit and
deserialized here, so a message that does not deserialize is reported, not silently dropped
by the middleware.
"""

import threading
import traceback

from rcl_interfaces.msg import SetParametersResult
from rclpy.serialization import deserialize_message
from vts_control.core.errors import VtsError
from vts_control.nodes.clock_watch import LockstepWatch
from vts_control.nodes.slack import Slack
from vts_control.nodes.status_outbox import StatusOutbox

#: default size limit of one incoming message, in bytes
MAX_MESSAGE_BYTES = 1 << 20


def size_refusal(data, max_bytes):
    """Return why ``data`` is refused by its size (it exceeds ``max_bytes``), or None."""
    if len(data) > max_bytes:
        return f'{len(data)} bytes exceed the limit of {max_bytes} bytes'
    return None


class CallbackGuard:
    """Wraps a node's callbacks and owns its ``~/status`` topic (std_msgs/String lines)."""

    def __init__(self, node):
        """Guard ``node``'s callbacks; create its ``~/status`` publisher."""
        self.node = node
        self.lock = threading.RLock()      # held by every callback of the node
        self.slack = Slack()               # told by the node when its 1 kHz answer is out
        self.outbox = StatusOutbox(node, self.slack)   # ~/status and the log, off the path
        self.errors = 0
        self.seen = set()            # places whose traceback was logged
        self.rejected = {}           # topic -> count of rejected messages
        # lock-step has no deadline and repeats bit for bit: status lines go out in place
        self.clock_watch = LockstepWatch(node, self)
        self.clock_watch.add_listener(self.outbox.set_inline)

    def say(self, text):
        """Publish a line on ``~/status`` (and log it at info level)."""
        self.outbox.put('info', text)

    def report(self, text):
        """Publish a problem on ``~/status`` and log it as a warning (throttled)."""
        self.outbox.put('warn', text)

    def answer(self, accepted, text):
        """Answer a command on ``~/status`` and the log: ``accepted: ...`` or ``rejected: ...``."""
        (self.say if accepted else self.report)(
            f'{"accepted" if accepted else "rejected"}: {text}')

    def close(self):
        """Write the queued status lines out; call before the node is destroyed."""
        self.outbox.close()

    def failed(self, what, error):
        """Log and report an unexpected exception of a callback."""
        self.errors += 1
        where = traceback.extract_tb(error.__traceback__)[-1] if error.__traceback__ else None
        place = f' at {where.filename.rsplit("/", 1)[-1]}:{where.lineno}' if where else ''
        text = (f'error in {what}: {type(error).__name__}: {error}{place}; the node keeps its '
                f'last good state')
        if place not in self.seen:             # the whole traceback once per place
            self.seen.add(place)
            self.outbox.put('trace', ''.join(traceback.format_exception(error)), publish=False)
        self.outbox.put('error', text)

    def reject(self, topic, text):
        """Count and report a message that fails validation (``text`` names value and limit)."""
        name = self.node.resolve_topic_name(topic)
        self.rejected[name] = self.rejected.get(name, 0) + 1
        self.report(f'rejected a message on {name}: {text}')

    def wrap(self, function, what, locked=True):
        """
        Return ``function`` wrapped so that no exception escapes it.

        ``locked``: hold the node's lock meanwhile (a caller that holds it already, like the
        fast path, passes False).
        """
        def guarded(*args):
            try:
                if not locked:
                    return function(*args)
                with self.lock:
                    return function(*args)
            except Exception as error:   # noqa: B902 - the point of the guard
                self.failed(what, error)
                return None
        return guarded

    def subscribe(self, msg_type, topic, callback, qos, max_bytes=MAX_MESSAGE_BYTES):
        """Subscribe ``callback(bytes)`` to ``topic``: raw, size-limited and guarded."""
        name = self.node.resolve_topic_name(topic)

        def on_bytes(data):
            refusal = size_refusal(data, max_bytes)
            if refusal:
                self.reject(name, refusal)
                return
            callback(data)
        return self.node.create_subscription(msg_type, topic, self.wrap(on_bytes, name), qos,
                                             raw=True)

    def subscribe_message(self, msg_type, topic, callback, qos, max_bytes=MAX_MESSAGE_BYTES):
        """Subscribe ``callback(msg)``; bytes that do not deserialize are reported."""
        name = self.node.resolve_topic_name(topic)
        type_name = f'{msg_type.__module__.split(".")[0]}/{msg_type.__name__}'

        def on_bytes(data):
            try:
                msg = deserialize_message(data, msg_type)
            except Exception as error:   # noqa: B902 - rclpy raises RMWError and others
                self.reject(name, f'{len(data)} bytes do not deserialize as {type_name} '
                            f'({type(error).__name__})')
                return
            callback(msg)
        return self.subscribe(msg_type, topic, on_bytes, qos, max_bytes)

    def service(self, function, what='service'):
        """Wrap a service callback: an exception answers ``success = false`` with the reason."""
        def guarded(request, response):
            try:
                with self.lock:
                    return function(request, response)
            except Exception as error:   # noqa: B902
                self.failed(what, error)
                if hasattr(response, 'success'):
                    response.success = False
                if hasattr(response, 'message'):
                    response.message = f'{type(error).__name__}: {error}'
                return response
        return guarded

    def parameters(self, function):
        """Wrap an on-set-parameters callback: a ValueError refuses the change with its text."""
        def guarded(parameters):
            try:
                with self.lock:
                    return function(parameters)
            except (ValueError, VtsError) as error:
                self.report(f'refused parameter {error}')
                return SetParametersResult(successful=False, reason=str(error))
            except Exception as error:   # noqa: B902
                self.failed('parameter callback', error)
                return SetParametersResult(successful=False,
                                           reason=f'{type(error).__name__}: {error}')
        return guarded
