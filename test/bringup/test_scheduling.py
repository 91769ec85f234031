"""``vts up --rt-priority``: SCHED_FIFO where granted, one line and normal scheduling where not."""

import os
import signal

import pytest
from ros_harness import next_domain_id
from vts_children import read_until, vts_child, vts_env, vts_run

from vts_control.nodes.scheduling import probe_priority

HEALTH = 'states/s'


def _up(*args):
    env = vts_env(next_domain_id())
    child = vts_child('up', '--processes', '--health-every', '0.5', *args, env=env)
    child.env = env             # for the tools run against it
    return child


def _stop(up, lines):
    up.send_signal(signal.SIGINT)
    output, _ = up.communicate(timeout=30.0)
    lines.append(output)
    assert up.returncode == 0, ''.join(lines)


def _children(pid):
    children = []
    for tid in os.listdir(f'/proc/{pid}/task'):     # each thread's own children
        with open(f'/proc/{pid}/task/{tid}/children') as f:
            children += [int(c) for c in f.read().split()]
    return children


def _policy(pid):
    try:
        return os.sched_getscheduler(pid)
    except ProcessLookupError:
        return None


def _command(pid):
    with open(f'/proc/{pid}/cmdline', 'rb') as f:
        return f.read().replace(b'\0', b' ').decode()


@pytest.mark.exclusive          # real time on SCHED_FIFO: alone, after the parallel part
def test_a_priority_out_of_range_is_one_line_and_the_graph_runs_on_normal_scheduling():
    up, lines = _up('--rt-priority', '200'), []
    try:
        assert read_until(up.stdout, HEALTH, lines, most=200), ''.join(lines)
    finally:
        _stop(up, lines)
    refusals = [line for line in lines if 'real-time priority 200' in line]
    assert len(refusals) == 1, ''.join(lines)
    assert 'outside the allowed range [0, 99]' in refusals[0]
    assert 'the graph runs with normal scheduling' in refusals[0]


@pytest.mark.exclusive
def test_on_fifo_the_nodes_are_real_time_and_the_parsing_worker_and_its_tracker_are_not():
    refusal = probe_priority(50)
    up, lines = _up('--rt-priority', '50'), []
    try:
        started = read_until(up.stdout, 'started /vts/link_controller', lines, most=200)
        link = int(started.split('pid ')[1].split(')')[0])
        helpers = {}
        for _ in range(40):         # health lines, 0.5 s apart
            if len(helpers) == 2 or not read_until(up.stdout, HEALTH, lines, most=20):
                break
            # the controller starts its parsing pool at its first state, off the 1 kHz thread
            helpers = {pid: _policy(pid) for pid in _children(link)
                       if 'multiprocessing' in _command(pid)}
        link_policy = _policy(link)
    finally:
        _stop(up, lines)
    if refusal:     # no rtprio rights here: said once, and everything on normal scheduling
        assert sum(refusal in line for line in lines) == 1, ''.join(lines)
        assert link_policy == os.SCHED_OTHER
    else:
        assert link_policy == os.SCHED_FIFO
    # the resource tracker and the worker: a Python start-up on SCHED_FIFO stalls the graph
    assert len(helpers) == 2 and set(helpers.values()) == {os.SCHED_OTHER}, helpers


@pytest.mark.exclusive
def test_vts_send_gets_its_answer_from_a_real_time_graph_on_fifo():
    # seen on 2026-12-24: under SCHED_FIFO the intake matched vts send's command first, the
    # controller accepted it, and its answer went out before it had matched vts send
    up, lines = _up('--rt-priority', '50'), []
    try:
        assert read_until(up.stdout, 'clock started', lines, most=200), ''.join(lines)
        for amplitude in (5, 4, 3):
            sent = vts_run('send', 'sine', '--amplitude-deg', str(amplitude), '--frequency',
                           '1.6', env=up.env, timeout=60.0)
            assert sent.returncode == 0 and sent.stdout.startswith('accepted'), (
                sent.stdout + sent.stderr)
    finally:
        _stop(up, lines)
