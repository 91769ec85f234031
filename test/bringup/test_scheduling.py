"""``vts up --rt-priority``: SCHED_FIFO where granted, one line and normal scheduling where not."""

import os
import re
import signal

import pytest
from ros_harness import next_domain_id
from vts_children import open_handles, read_until, vts_child, vts_env, vts_run

from vts_control.nodes.scheduling import cpu_list, probe_priority

HEALTH = 'states/s'
LATENCY = '/dev/cpu_dma_latency'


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
def test_a_priority_a_cpu_or_a_latency_out_of_range_is_one_line_and_the_graph_runs_without():
    up, lines = _up('--rt-priority', '200', '--cpu-latency', '-5', '--rt-cpu', '4096'), []
    try:
        assert read_until(up.stdout, HEALTH, lines, most=200), ''.join(lines)
        held = open_handles(up.pid, LATENCY)
    finally:
        _stop(up, lines)
    refusals = [line for line in lines if 'real-time priority 200' in line]
    assert len(refusals) == 1, ''.join(lines)
    assert 'outside the allowed range [0, 99]' in refusals[0]
    assert 'the graph runs with normal scheduling' in refusals[0]
    refusals = [line for line in lines if 'CPU wake-up latency -5 us' in line]
    assert len(refusals) == 1 and not held, ''.join(lines)
    assert 'is outside [0, 2000000000]; idle CPUs sleep as the kernel chooses' in refusals[0]
    refusals = [line for line in lines if 'CPU 4096' in line]
    assert len(refusals) == 1, ''.join(lines)
    assert 'is not one this process may run on' in refusals[0]
    assert refusals[0].endswith('; the nodes run on every CPU\n')


def _started(lines):
    """Return {node name: pid} of the ``started`` lines of ``vts up``."""
    found = (re.search(r'started /vts/(\w+) \(pid (\d+)\)', line) for line in lines)
    return {match.group(1): int(match.group(2)) for match in found if match}


@pytest.mark.exclusive
def test_on_fifo_the_nodes_are_real_time_and_the_parsing_worker_and_its_tracker_are_not():
    refusal = probe_priority(50)
    allowed = os.sched_getaffinity(0)
    cpu = max(allowed)      # the simulator and the link controller share it
    up, lines = _up('--rt-priority', '50', '--cpu-latency', '0', '--rt-cpu', str(cpu)), []
    try:
        started = read_until(up.stdout, 'started /vts/link_controller', lines, most=200)
        held = open_handles(up.pid, LATENCY)    # vts up holds the wake-up latency, as asked
        link = int(started.split('pid ')[1].split(')')[0])
        helpers = {}
        for _ in range(40):         # health lines, 0.5 s apart
            if len(helpers) == 2 or not read_until(up.stdout, HEALTH, lines, most=20):
                break
            # the controller starts its parsing pool at its first state, off the 1 kHz thread
            helpers = {pid: (_policy(pid), os.sched_getaffinity(pid)) for pid in _children(link)
                       if 'multiprocessing' in _command(pid)}
        link_policy = _policy(link)
        placed = {name: os.sched_getaffinity(pid) for name, pid in _started(lines).items()}
    finally:
        _stop(up, lines)
    if refusal:     # no rtprio rights here: said once, and everything on normal scheduling
        assert sum(refusal in line for line in lines) == 1, ''.join(lines)
        assert link_policy == os.SCHED_OTHER
    else:
        assert link_policy == os.SCHED_FIFO
    said = [line for line in lines if 'CPU wake-up latency' in line]
    if os.access(LATENCY, os.W_OK):
        assert held and said == [f'vts up: CPU wake-up latency held at 0 us ({LATENCY}) '
                                 'while the graph runs\n'], ''.join(lines)
    else:           # not root: said once, and not held
        assert not held and len(said) == 1 and 'not held' in said[0], ''.join(lines)
    others = (allowed - {cpu}) or {cpu}
    assert placed == {'vts_sim_node': {cpu}, 'link_controller': {cpu}, 'tone_estimator': allowed,
                      'stiffness_controller': others}, ''.join(lines)
    # the resource tracker and the worker: a Python start-up on SCHED_FIFO stalls the graph
    # and not on the link controller's CPU alone either: on every CPU
    assert len(helpers) == 2 and all(helper == (os.SCHED_OTHER, allowed)
                                     for helper in helpers.values()), helpers


@pytest.mark.exclusive
def test_vts_send_gets_its_answer_from_a_real_time_graph_on_fifo_the_pair_on_the_last_cpu():
    # seen on 2026-12-24: under SCHED_FIFO the intake matched vts send's command first, the
    # controller accepted it, and its answer went out before it had matched vts send
    up, lines = _up('--rt-priority', '50'), []
    try:
        assert read_until(up.stdout, 'clock started', lines, most=200), ''.join(lines)
        assert not open_handles(up.pid, LATENCY)    # the kernel's unless asked
        for amplitude in (5, 4, 3):
            sent = vts_run('send', 'sine', '--amplitude-deg', str(amplitude), '--frequency',
                           '1.6', env=up.env, timeout=60.0)
            assert sent.returncode == 0 and sent.stdout.startswith('accepted'), (
                sent.stdout + sent.stderr)
    finally:
        _stop(up, lines)
    allowed = os.sched_getaffinity(0)
    placed = [line for line in ''.join(lines).splitlines() if 'link controller of' in line]
    if probe_priority(50) or len(allowed) < 2:      # the default pins only on SCHED_FIFO
        assert placed == [], ''.join(lines)
    else:                                           # and with a CPU to choose
        assert placed == [f'vts up: the simulator and the link controller of /vts on CPU '
                          f'{max(allowed)}; the stiffness controllers on CPU '
                          f'{cpu_list(allowed - {max(allowed)})}'], ''.join(lines)


@pytest.mark.exclusive
def test_an_actuator_on_one_cpu_in_processes_mode_is_warned_of_once_and_runs():
    cpu = max(os.sched_getaffinity(0))
    run = vts_run('up', '--processes', '--duration', '3', env=vts_env(next_domain_id()),
                  timeout=90.0, preexec_fn=lambda: os.sched_setaffinity(0, {cpu}))
    warnings = [line for line in run.stdout.splitlines() if 'needs about' in line]
    assert warnings == ['vts up: warning: --processes with 1 actuator needs about 1.4 CPUs in '
                        'real time (recorder included) and this process may use 1: the loops '
                        'will miss deadlines and the recorder lose states; --composed takes '
                        'about half as much'], run.stdout + run.stderr
    assert run.returncode == 0 and 'clock started' in run.stdout, run.stdout + run.stderr
