"""Small message helpers shared by the nodes: stamps, JointState topics, diagnostics."""

from builtin_interfaces.msg import Duration, Time
from sensor_msgs.msg import JointState
from vts_control.core.measurement import check_joint_state, StateRejected
from vts_control.nodes import topics
from vts_control.nodes.cdr import CdrError, JointStateDecoder, JointStateEncoder, NANOSECONDS
from vts_control.nodes.diagnostics_cdr import encode_diagnostics, StatusData
from vts_control.nodes.fast_path import FastPath


def stamp_from_ns(nanoseconds):
    """Return a builtin_interfaces/Time for an integer number of nanoseconds."""
    return Time(sec=int(nanoseconds // NANOSECONDS), nanosec=int(nanoseconds % NANOSECONDS))


def duration_from_s(seconds):
    """Return a builtin_interfaces/Duration of ``seconds`` to the nearest nanosecond."""
    sec, nanosec = divmod(int(round(seconds * NANOSECONDS)), NANOSECONDS)
    return Duration(sec=sec, nanosec=nanosec)


def stamp_to_ns(stamp):
    """Return the integer nanoseconds of a builtin_interfaces/Time."""
    return stamp.sec * NANOSECONDS + stamp.nanosec


def diagnostics_bytes(node, stamp_ns, level, message, values):
    """
    Return the serialized DiagnosticArray of ``node``'s one status, stamped ``stamp_ns``.

    The status is named by the node's fully qualified name and its hardware id is the
    node's namespace (the actuator), so several actuators on one ``/diagnostics`` stay apart.
    Built in plain Python (:mod:`.diagnostics_cdr`): rclpy's conversion of the message held
    the GIL 0.3-1.5 ms beside a composed graph's 1 kHz thread.
    """
    return encode_diagnostics(stamp_ns, [StatusData(
        level, node.get_fully_qualified_name(), message, node.get_namespace(),
        {str(k): str(v) for k, v in values.items()})])


class JointStatePublisher:
    """
    A JointState publisher with fixed joint names that sends CDR bytes (:mod:`.cdr`).

    ``publish(stamp_ns, position, velocity, effort)`` takes plain sequences of floats; the
    subscribers see an ordinary ``sensor_msgs/JointState``. For optional 1 kHz topics,
    ``if pub.listened(stamp_ns): pub.publish(stamp_ns, ...)`` skips the work while nobody
    subscribes. On a composed real-time graph every DDS write leaves by the process's DDS outbox
    (:mod:`.dds_outbox`), which also counts the DDS listeners, so the caller makes no DDS
    call; on its fast path (:mod:`.fast_path`) the subscribers in this process get the
    values directly, and DDS carries the message only to listeners elsewhere.
    """

    #: stamp time between two looks at the count in :meth:`listened` (ns): counted in calls
    #: (100), a recorder that joined a 20 Hz topic got nothing for up to 5 s; in stamps, not
    #: wall time, a lock-step run decides the same way each time
    LISTENER_CHECK_NS = 100_000_000

    def __init__(self, node, topic, names, qos):
        """Create the publisher on ``node``."""
        self.publisher = node.create_publisher(JointState, topic, qos)
        self.topic = self.publisher.topic_name  # asked once: each ask is an rclpy call
        self.encoder = JointStateEncoder(names)
        self.names = tuple(names)
        self.next_check_ns, self.has_listeners = -1, True     # -1: none asked yet
        self.fast = FastPath.of(node, self.topic)
        if self.fast is not None:
            self.fast.advertise(self.topic)
        self.outbox = FastPath.outbox_of(node)
        self.dds = FastPath.watch(node, self.publisher)

    def listened(self, stamp_ns):
        """
        Tell whether anyone subscribes, for a message stamped ``stamp_ns``.

        Asked on the first call, then once per 0.1 s of stamps (and when the stamps go back:
        a restarted clock).
        """
        if not self.next_check_ns - self.LISTENER_CHECK_NS <= stamp_ns < self.next_check_ns:
            self.has_listeners = self.get_subscription_count() > 0
            self.next_check_ns = stamp_ns + self.LISTENER_CHECK_NS
        return self.has_listeners

    def publish(self, stamp_ns, position=(), velocity=(), effort=()):
        """Publish one state stamped ``stamp_ns`` (integer ns)."""
        if self.fast is not None:
            self.fast.deliver(self.topic, stamp_ns, self.names, position, velocity, effort)
        if self.outbox is None:
            self.publisher.publish(self.encoder.encode(stamp_ns, position, velocity, effort))
        elif self.dds.count:                 # DDS listeners: the copy leaves by the outbox
            self.outbox.post(self.publisher,
                             self.encoder.encode(stamp_ns, position, velocity, effort))

    def get_subscription_count(self):
        """Return the number of matched subscriptions (those on the fast path included)."""
        inside = len(self.fast.subscribers[self.topic]) if self.fast else 0
        return self.dds.count + inside


def checked_joint_state(node, msg, rod, need_torque=True):
    """
    Return the :class:`~vts_control.core.measurement.Measurement` of one joint state.

    None if it fails the checks at the edge (names, lengths, finite values, the bearing within
    ``rod``'s travel): then it is rejected on the node's ``~/status`` with the value.
    """
    try:
        return check_joint_state(msg.name, msg.position, msg.velocity, msg.effort,
                                 (rod.min_bearing_position, rod.max_bearing_position),
                                 need_torque)
    except StateRejected as error:
        node.guard.reject(topics.JOINT_STATES, str(error))
        return None


def subscribe_joint_states(node, topic, callback, qos, skip_when_busy=False):
    """
    Subscribe ``callback(JointStateData)`` to ``topic``, decoding the CDR bytes (:mod:`.cdr`).

    The callback runs under the node's :class:`~vts_control.nodes.guard.CallbackGuard`
    (``node.guard``); a message that does not decode is counted and reported, then dropped.
    ``skip_when_busy``: on a composed graph's fast path, a message that finds the node's
    lock held is not delivered rather than wait (:mod:`.fast_path`).
    """
    decoder = JointStateDecoder()
    guard = node.guard
    name = node.resolve_topic_name(topic)
    fast = FastPath.of(node, name)
    if fast is not None:
        return fast.subscribe(name, node, guard.wrap(callback, name, locked=False),
                              skip_when_busy)

    def on_bytes(data):
        try:
            state = decoder.decode(data)
        except CdrError as error:
            guard.reject(name, str(error))
            return
        callback(state)
    return guard.subscribe(JointState, topic, on_bytes, qos, max_bytes=64 * 1024)
