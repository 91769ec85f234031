"""
The 1 kHz path of a composed real-time graph, in one thread: intra-process delivery.

On these machines a message that crosses DDS between two threads costs about 85 us of CPU
to receive and 40 us to send (measured, even within one process), and a composed graph
shares one GIL: the states, the drive and the bearing commands alone would take most of a
core. In a composed graph in real time the simulator's tick thread therefore hands each
state straight to the controllers' callbacks and each command straight back to the
simulator (no serialization, no wake-up): the whole loop runs on that thread in about
0.2 ms. The other topics, and every listener outside the process (the recorder, a probe),
still go through DDS. Each node's callbacks hold its guard's lock, so a state delivered
here never runs beside that node's own timers or services. A subscriber that may skip a
state (``skip_when_busy``: the stiffness controller, which answers one state per 5 ms)
does not make the tick wait for its lock: a state that finds the node busy (its first move
decision, 0.7-1.4 ms, runs under that lock) goes to the next subscriber, and the node takes
the next one. The tick's own work had then reached 1.7-3 ms, and the next tick was late.

Lock-step does not use it: there the clock answers messages, and a direct call would recurse.
"""

import threading

from rclpy.serialization import serialize_message
from vts_control.nodes.cdr import JointStateData
from vts_control.nodes.dds_outbox import DdsOutbox


class FastPath:
    """The intra-process routes of one context: topic -> publishers, subscriber callbacks."""

    _routes = {}
    _lock = threading.Lock()

    def __init__(self, names):
        """Carry the fully qualified topics ``names`` inside the process."""
        self.names = set(names)
        self.subscribers = {name: [] for name in self.names}
        self.publishers = dict.fromkeys(self.names, 0)
        self.skipped = dict.fromkeys(self.names, 0)       # states a busy subscriber skipped
        self.outbox = DdsOutbox()         # every DDS write of the process (:mod:`.dds_outbox`)

    @classmethod
    def enable(cls, context, names):
        """Carry ``names`` inside the process for every node of ``context``."""
        with cls._lock:
            cls._routes[id(context)] = path = cls(names)
        return path

    @classmethod
    def disable(cls, context):
        """Forget the routes of ``context``."""
        with cls._lock:
            path = cls._routes.pop(id(context), None)
        if path is not None:
            path.outbox.close()

    @classmethod
    def outbox_of(cls, node):
        """Return the DDS outbox of ``node``'s process on a composed graph (None: none)."""
        path = cls._routes.get(id(node.context))
        return path.outbox if path is not None else None

    @classmethod
    def publish(cls, node, publisher, message):
        """
        Publish ``message`` (a message or CDR bytes) from ``node``.

        On a composed real-time graph the write goes through the process's DDS outbox, so
        that no thread of the process waits in a DDS write holding the GIL; elsewhere it is
        ``publisher.publish(message)``.
        """
        outbox = cls.outbox_of(node)
        if outbox is None:
            publisher.publish(message)
            return
        data = message if isinstance(message, bytes) else serialize_message(message)
        outbox.post(publisher, data)

    @classmethod
    def watch(cls, node, publisher):
        """
        Return what counts ``publisher``'s DDS subscriptions: its ``count``.

        On a composed real-time graph the outbox's count (no DDS call by the caller);
        elsewhere the publisher is asked each time.
        """
        outbox = cls.outbox_of(node)
        return outbox.watch(publisher) if outbox is not None else _AskEachTime(publisher)

    @classmethod
    def of(cls, node, topic):
        """Return the fast path that carries ``topic`` for ``node`` (None: DDS)."""
        path = cls._routes.get(id(node.context))
        return path if path is not None and topic in path.names else None

    def subscribe(self, topic, node, callback, skip_when_busy=False):
        """Deliver ``topic`` to ``callback(JointStateData)`` under ``node``'s guard lock."""
        self.subscribers[topic].append((node.guard.lock, callback, skip_when_busy))
        return _Route(self, topic)

    def advertise(self, topic):
        """Count one publisher of ``topic`` in this process."""
        self.publishers[topic] += 1

    def deliver(self, topic, stamp_ns, names, position, velocity, effort):
        """Hand one message to every subscriber of ``topic`` in this process."""
        subscribers = self.subscribers[topic]
        if not subscribers:
            return
        data = JointStateData(stamp_ns, names, tuple(position), tuple(velocity), tuple(effort))
        for lock, callback, skip_when_busy in subscribers:
            if not lock.acquire(blocking=not skip_when_busy):
                self.skipped[topic] += 1
                continue
            try:
                callback(data)
            finally:
                lock.release()


class _Route:
    """What a fast-path subscription answers in place of an rclpy Subscription."""

    def __init__(self, path, topic):
        self.path, self.topic = path, topic
        self.topic_name = topic

    def get_publisher_count(self):
        """Return the publishers of the topic in this process."""
        return self.path.publishers[self.topic]


class _AskEachTime:
    """A publisher's DDS subscriptions, asked at each read (no outbox in the process)."""

    def __init__(self, publisher):
        self.publisher = publisher

    @property
    def count(self):
        """Return the publisher's matched subscriptions now."""
        return self.publisher.get_subscription_count()
