"""The composed graph's fast path: a busy subscriber that may skip does not hold the tick."""

import threading
from types import SimpleNamespace

from vts_control.nodes.fast_path import FastPath

TOPIC = '/vts/joint_states'


def subscriber(path, skip_when_busy):
    """Subscribe a node-like owner of a guard lock; return (its lock, what it received)."""
    owner = SimpleNamespace(guard=SimpleNamespace(lock=threading.RLock()))
    received = []
    path.subscribe(TOPIC, owner, received.append, skip_when_busy)
    return owner.guard.lock, received


def test_a_state_that_finds_a_skipping_subscriber_busy_goes_on_without_it():
    path = FastPath([TOPIC])
    link_lock, link = subscriber(path, skip_when_busy=False)
    bearing_lock, bearing = subscriber(path, skip_when_busy=True)
    held, release = threading.Event(), threading.Event()

    def busy():                       # the node's main thread, deciding a move
        with bearing_lock:
            held.set()
            release.wait(10.0)
    worker = threading.Thread(target=busy)
    worker.start()
    assert held.wait(10.0)
    path.deliver(TOPIC, 1_000_000, ('link',), (0.1,), (0.0,), (0.0,))
    assert [s.stamp_ns for s in link] == [1_000_000] and bearing == []
    assert path.skipped[TOPIC] == 1
    release.set()
    worker.join(10.0)
    path.deliver(TOPIC, 2_000_000, ('link',), (0.1,), (0.0,), (0.0,))
    assert [s.stamp_ns for s in bearing] == [2_000_000] and len(link) == 2


def test_a_subscriber_that_may_not_skip_gets_every_state_after_the_lock_frees():
    path = FastPath([TOPIC])
    lock, link = subscriber(path, skip_when_busy=False)
    lock.acquire()
    delivered = threading.Thread(target=path.deliver,
                                 args=(TOPIC, 5, ('link',), (0.0,), (0.0,), (0.0,)))
    delivered.start()
    delivered.join(0.2)               # it waits for the lock: the link controller's every state
    assert delivered.is_alive() and link == []
    lock.release()
    delivered.join(10.0)
    assert not delivered.is_alive() and [s.stamp_ns for s in link] == [5]
