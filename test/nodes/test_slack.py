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
    slack, waited = Slack(), []
    slack.answered()                          # an answer before the helper asked: not its own

    def helper():
        began = time.monotonic()
        slack.wait()
        waited.append(time.monotonic() - began)
    thread = threading.Thread(target=helper)
    thread.start()
    thread.join(5.0)
    # no answer came: it went after WAIT_S (the job is not held when no states flow)
    assert len(waited) == 1 and waited[0] >= 0.9 * WAIT_S, waited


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
