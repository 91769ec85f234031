"""
DDS writes that never stop a composed graph's 1 kHz tick: a thread of their own, no GIL held.

Under ``ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST`` rmw_fastrtps (Jazzy) gives every
participant a shared-memory transport beside its UDP ones, whatever the profile says. When a
participant that announces shared-memory locators joins (any ROS 2 process without the
project's profile: ``ros2 service call``, rqt), Fast DDS opens its ports while holding the
participant's send-resources mutex, and a port's health check can wait up to a third of a
second in there. Every write of the participant waits on that mutex, and rclpy's
``Publisher.publish`` holds the GIL all the while: the whole process stands still with it.

So on a composed graph's fast path the tick hands each DDS copy (the CDR bytes for the
DDS subscribers) to :class:`DdsOutbox`, whose thread writes it with
``rcl_publish_serialized_message`` called through :mod:`ctypes`, which releases the GIL for
the call. A write that waits then holds up that thread alone: the loop closes inside the
process (:mod:`.fast_path`) and the copies follow, in order, once the write returns. The
tick makes no DDS call at all: the outbox thread also counts each watched publisher's
subscriptions (``rcl_publisher_get_subscription_count``, GIL released) every
:data:`REFRESH_S`, and the tick reads the last count (:meth:`DdsOutbox.watch`).

In a composed graph's process every topic the project's code writes leaves this way, on the
fast path or not (:class:`~vts_control.nodes.messages.JointStatePublisher`,
:meth:`~vts_control.nodes.fast_path.FastPath.publish`). Before, the topics off the fast path
were written by the tick itself, and it stood 333 ms once in rclpy's write of
``link_reference`` (timed beside joining processes, ``bench/bench_join_stall.py``;
docs/realtime.md, Transports).
The ``/rosout`` lines take it too (:mod:`.rosout`). What it does not carry: rclpy's own
writes of a service's response and of ``/parameter_events``, which still hold the GIL
through such a wait.
"""

import ctypes
import queue
import threading
import time

from vts_control.nodes.scheduling import normal_scheduling

#: DDS copies the outbox holds before it drops the newest and counts it (about 8 s at 1 kHz)
CAPACITY = 50_000
#: s between two counts of the watched publishers' subscriptions
REFRESH_S = 0.1


class _Allocator(ctypes.Structure):
    _fields_ = [('allocate', ctypes.c_void_p), ('deallocate', ctypes.c_void_p),
                ('reallocate', ctypes.c_void_p), ('zero_allocate', ctypes.c_void_p),
                ('state', ctypes.c_void_p)]


class _SerializedMessage(ctypes.Structure):
    """rcl_serialized_message_t (rcutils_uint8_array_t): the writer only reads the bytes."""

    _fields_ = [('buffer', ctypes.c_void_p), ('buffer_length', ctypes.c_size_t),
                ('buffer_capacity', ctypes.c_size_t), ('allocator', _Allocator)]


class _Rcl:
    """The two rcl calls of the outbox, from the librcl that rclpy loaded (GIL released)."""

    def __init__(self):
        with open('/proc/self/maps') as maps:
            paths = {line.split()[-1] for line in maps
                     if line.rstrip().endswith('/librcl.so')}
        if len(paths) != 1:
            raise OSError(f'librcl.so loaded {len(paths)} times in this process (want one)')
        library = ctypes.CDLL(paths.pop())
        self.publish = library.rcl_publish_serialized_message
        self.publish.argtypes = [ctypes.c_void_p, ctypes.POINTER(_SerializedMessage),
                                 ctypes.c_void_p]
        self.count = library.rcl_publisher_get_subscription_count
        self.count.argtypes = [ctypes.c_void_p, ctypes.POINTER(ctypes.c_size_t)]
        self.publish.restype = self.count.restype = ctypes.c_int


class Watched:
    """A publisher's subscriptions outside the process, as the outbox thread last counted."""

    __slots__ = ('publisher', 'count')

    def __init__(self, publisher):
        """Start from the count now (asked once, here, not on the 1 kHz path)."""
        self.publisher, self.count = publisher, publisher.get_subscription_count()


def _what(args):
    """Name what failed: a write to a topic, or counting a topic's listeners."""
    doing, publisher = 'writing to', args[0]
    if isinstance(publisher, Watched):
        doing, publisher = 'counting the listeners of', publisher.publisher
    try:
        return f'{doing} {publisher.topic_name}'
    except Exception:                          # noqa: B902 - a destroyed publisher
        return f'{doing} a destroyed publisher'


class DdsOutbox:
    """One thread that writes serialized messages to DDS in order, without the GIL."""

    def __init__(self, name='vts_dds_outbox', capacity=CAPACITY):
        """Prepare the outbox; :meth:`post` starts its thread on first use."""
        self.name, self.capacity = name, capacity
        self.queue = queue.SimpleQueue()
        self.dropped = self.failed = self.written = 0
        self.closed = False
        self.last_error = ''
        self.write_max = 0.0                  # s: the longest write (what the tick was spared)
        self.watched = []
        self.thread = None
        self._rcl = None
        self._lock = threading.Lock()

    def watch(self, publisher):
        """Return a :class:`Watched` whose ``count`` the outbox thread keeps up to date."""
        watched = Watched(publisher)
        with self._lock:
            self.watched.append(watched)
        if self.thread is None:
            self._start()
        return watched

    def post(self, publisher, data):
        """Queue ``data`` (CDR bytes) for ``publisher`` (an rclpy Publisher); never blocks."""
        if self.closed:                      # its publishers may be gone: counted, not sent
            self.dropped += 1
            return
        if self.thread is None:
            self._start()
        if self.queue.qsize() >= self.capacity:
            self.dropped += 1
            return
        self.queue.put((publisher, data))

    def _start(self):
        with self._lock:
            if self.thread is not None:
                return
            try:
                self._rcl = _Rcl()
            except (OSError, AttributeError) as error:   # no /proc, a librcl we cannot reach
                self.last_error = f'writes hold the GIL: {error}'
            self.thread = threading.Thread(target=self._run, name=self.name, daemon=True)
            self.thread.start()

    def _run(self):
        normal_scheduling()                 # a no-op unless the process is on SCHED_FIFO
        counted = time.monotonic()
        while True:
            try:
                item = self.queue.get(timeout=REFRESH_S)
            except queue.Empty:
                item = ()
            if item is None:
                return
            if time.monotonic() - counted >= REFRESH_S:
                counted = time.monotonic()
                self._count()
            if item:
                self._guarded(self._write, *item)

    def _guarded(self, work, *args):
        try:
            work(*args)
        except Exception as error:            # noqa: B902 - the thread must live on
            self.failed += 1
            self.last_error = f'{_what(args)}: {error!r}'

    def _count(self):
        with self._lock:
            watched = list(self.watched)
        for entry in watched:            # one destroyed publisher: the others still count
            self._guarded(self._count_one, entry)

    def _count_one(self, entry):
        if self._rcl is None:
            entry.count = entry.publisher.get_subscription_count()
            return
        count = ctypes.c_size_t(0)
        with entry.publisher.handle:     # held in use: not destroyed under the call
            code = self._rcl.count(ctypes.c_void_p(entry.publisher.handle.pointer),
                                   ctypes.byref(count))
        if code == 0:
            entry.count = count.value

    def _write(self, publisher, data):
        started = time.perf_counter()
        if self._rcl is None:
            publisher.publish(data)
        else:
            message = _SerializedMessage(ctypes.cast(ctypes.c_char_p(data), ctypes.c_void_p),
                                         len(data), len(data), _Allocator())
            # held in use, as rclpy's own publish does: a node destroyed meanwhile (the
            # shutdown) waits for the write instead of freeing the publisher under it
            with publisher.handle:
                code = self._rcl.publish(ctypes.c_void_p(publisher.handle.pointer),
                                         ctypes.byref(message), None)
            if code != 0:
                raise RuntimeError(f'rcl_publish_serialized_message returned {code}')
        self.written += 1
        self.write_max = max(self.write_max, time.perf_counter() - started)

    def close(self, timeout=5.0):
        """Write what is queued, then end the thread (before its publishers are destroyed)."""
        self.closed = True
        if self.thread is None:
            return True
        self.queue.put(None)
        self.thread.join(timeout)
        return not self.thread.is_alive()
