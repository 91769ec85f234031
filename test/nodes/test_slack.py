"""The gate that lets a 1 kHz node's helpers run only once its answer of the period is out."""

import threading
import time

from vts_control.nodes.slack import Slack, WAIT_S


def test_deferred_starts_wait_for_the_answer_and_go_in_order():
    slack, started = Slack(), []
    slack.defer(lambda: started.append('points'))
    slack.defer(lambda: started.append('tones'))
    assert started == []                  # the answer is still being computed
    slack.answered()
    assert started == ['points', 'tones']
    slack.answered()                          # each starts once
    assert started == ['points', 'tones']


def test_a_helper_waits_for_the_next_answer_not_for_an_old_one():
    slack, woke = Slack(), threading.Event()
    slack.answered()                          # an answer before the helper asked: not its own

    def helper():
        slack.wait()
        woke.set()
    thread = threading.Thread(target=helper)
    thread.start()
    opened = time.monotonic()
    assert woke.wait(5.0)
    thread.join()
    # no answer came: it went after WAIT_S (the job is not held when no states flow)
    assert time.monotonic() - opened >= 0.9 * WAIT_S


def test_a_waiting_helper_goes_when_the_answer_is_out():
    slack, woke = Slack(), threading.Event()

    def helper():
        slack.wait(timeout=60.0)
        woke.set()
    thread = threading.Thread(target=helper)
    thread.start()
    deadline = time.monotonic() + 5.0
    while not woke.wait(0.001) and time.monotonic() < deadline:
        slack.answered()                      # the 1 kHz path: one answer a period
    assert woke.is_set()                  # an answer woke it, long before its 60 s
    thread.join()
