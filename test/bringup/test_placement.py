"""Where ``vts up --rt-cpu`` puts the 1 kHz nodes, and the one line for a CPU it may not use."""

import argparse
import json
import os

import pytest

from vts_control.bringup.launcher import UpOptions
from vts_control.bringup.placement import (crowding, FAST_NODES, first_pair_cpu,
                                           node_placement, pair_cpus)
from vts_control.cli.up_tool import rt_cpu
from vts_control.nodes.scheduling import check_cpu, cpu_list, probe_priority


@pytest.mark.parametrize('cpus, text', [({0}, '0'), ({0, 1}, '0-1'), ({0, 1, 2, 5}, '0-2,5'),
                                        ({3, 7, 8, 9, 11}, '3,7-9,11')])
def test_a_set_of_cpus_is_written_as_the_kernel_writes_one(cpus, text):
    assert cpu_list(cpus) == text


@pytest.mark.parametrize('cpu', [2, -1, True, 1.0, '1'])
def test_a_cpu_outside_the_allowed_set_is_one_line_naming_it_and_the_set(cpu):
    assert check_cpu(cpu, {0, 1}) == f'CPU {cpu!r} is not one this process may run on (0-1)'
    assert check_cpu(1, {0, 1}) == ''


def _placed(placement):
    """Run each ``preexec_fn`` in a child (as Popen would) and return where it put the child."""
    placed = {}
    for name, preexec in placement.items():
        reader, writer = os.pipe()
        pid = os.fork()
        if pid == 0:            # the child: place itself, report, leave at once
            try:
                os.close(reader)
                preexec()
                os.write(writer, json.dumps([os.sched_getscheduler(0),
                                             sorted(os.sched_getaffinity(0))]).encode())
            finally:
                os._exit(0)
        os.close(writer)
        with os.fdopen(reader) as stream:
            policy, cpus = json.loads(stream.read())
            placed[name] = (policy, cpus)
        os.waitpid(pid, 0)
    return placed


def test_the_pair_shares_the_cpu_and_the_stiffness_controller_gets_the_others():
    allowed = os.sched_getaffinity(0)
    cpu, lines = max(allowed), []
    placement = node_placement(UpOptions(processes=True, rt_cpu=cpu), 0, lines.append)
    others = sorted(allowed - {cpu}) or [cpu]
    assert _placed(placement) == {('/vts', 'vts_sim_node'): (os.SCHED_OTHER, [cpu]),
                                  ('/vts', 'link_controller'): (os.SCHED_OTHER, [cpu]),
                                  ('/vts', 'stiffness_controller'): (os.SCHED_OTHER, others)}
    assert lines == [f'the simulator and the link controller of /vts on CPU {cpu}; the '
                     f'stiffness controllers on CPU {cpu_list(others)}']


@pytest.mark.parametrize('first, namespaces, pairs', [
    (1, ('/a', '/b'), {'/a': 1, '/b': 0}), (0, ('/a', '/b', '/c'), {'/a': 0, '/b': 3, '/c': 1}),
    (3, ('/a',), {'/a': 3})])
def test_each_actuator_s_pair_gets_the_next_lower_cpu(first, namespaces, pairs):
    # two pairs on one CPU answered 6 % of the states in the next period (bench_actuators.py)
    assert pair_cpus(first, {0, 1, 3}, namespaces) == pairs


def test_with_two_actuators_the_pairs_take_two_cpus_and_the_rest_goes_to_the_others():
    allowed = os.sched_getaffinity(0)
    if len(allowed) < 2:
        pytest.skip('one CPU: both pairs share it')
    cpu, lines = max(allowed), []
    low = max(allowed - {cpu})
    options = UpOptions(processes=True, rt_cpu=cpu, namespaces=('/a', '/b'))
    placed = _placed(node_placement(options, 0, lines.append))
    others = sorted(allowed - {cpu, low}) or sorted(allowed)
    assert placed == {('/a', 'vts_sim_node'): (os.SCHED_OTHER, [cpu]),
                      ('/a', 'link_controller'): (os.SCHED_OTHER, [cpu]),
                      ('/b', 'vts_sim_node'): (os.SCHED_OTHER, [low]),
                      ('/b', 'link_controller'): (os.SCHED_OTHER, [low]),
                      ('/a', 'stiffness_controller'): (os.SCHED_OTHER, others),
                      ('/b', 'stiffness_controller'): (os.SCHED_OTHER, others)}
    assert lines == [f'the simulator and the link controller of /a on CPU {cpu}, of /b on CPU '
                     f'{low}; the stiffness controllers on CPU {cpu_list(others)}']


def test_a_cpu_this_process_may_not_use_pins_nothing_and_says_so_once():
    lines = []
    assert node_placement(UpOptions(processes=True, rt_cpu=4096), 0, lines.append) == {}
    assert len(lines) == 1 and lines[0].startswith('CPU 4096 is not one this process may run')
    assert lines[0].endswith('; the nodes run on every CPU')


def _fifo_granted():
    if probe_priority(50):
        pytest.skip('SCHED_FIFO is not permitted here: vts up would grant no priority')
    return 50


def test_without_sched_fifo_or_with_rt_cpu_off_the_nodes_start_as_they_are():
    lines = []
    assert node_placement(UpOptions(processes=True), 0, lines.append) == {}
    assert lines == []
    options = UpOptions(processes=True, rt_cpu='off')
    placed = _placed(node_placement(options, _fifo_granted(), lines.append))
    assert set(placed) == {('/vts', name) for name in FAST_NODES}
    allowed = sorted(os.sched_getaffinity(0))
    assert all(cpus == allowed for _, cpus in placed.values()) and lines == []


@pytest.mark.parametrize('processes, lockstep, priority, allowed, cpu', [
    (True, False, 50, {0, 1}, 1), (True, False, 50, {0, 2, 5}, 5),
    (True, False, 0, {0, 1}, None),         # normal scheduling: the pair was not measured
    (True, False, 50, {3}, None),           # one CPU: nothing to choose
    (True, True, 50, {0, 1}, None),         # lock-step: no deadline to meet
    (False, False, 50, {0, 1}, None)])      # composed: the 1 kHz path is one thread
def test_by_default_the_pair_goes_on_the_last_cpu_on_sched_fifo_only(
        processes, lockstep, priority, allowed, cpu):
    options = UpOptions(processes=processes, lockstep=lockstep)
    assert first_pair_cpu(options, priority, allowed) == cpu
    assert first_pair_cpu(UpOptions(processes=True, rt_cpu='off'), 50, {0, 1}) is None
    assert first_pair_cpu(UpOptions(processes=True, rt_cpu=0), 0, {0, 1}) == 0


def test_the_default_on_sched_fifo_places_the_pair_and_says_where():
    allowed = os.sched_getaffinity(0)
    if len(allowed) < 2:
        pytest.skip('one CPU: the default pins nothing')
    lines = []
    placed = _placed(node_placement(UpOptions(processes=True), _fifo_granted(), lines.append))
    cpu = max(allowed)
    assert placed[('/vts', 'vts_sim_node')][1] == placed[('/vts', 'link_controller')][1] == [cpu]
    assert placed[('/vts', 'stiffness_controller')][1] == sorted(allowed - {cpu})
    assert lines == [f'the simulator and the link controller of /vts on CPU {cpu}; the '
                     f'stiffness controllers on CPU {cpu_list(allowed - {cpu})}']


@pytest.mark.parametrize('processes, count, cpus, need', [
    (True, 2, 2, 2.8), (True, 1, 1, 1.4), (False, 3, 2, 2.1), (True, 3, 4, 4.2)])
def test_more_actuators_than_the_cpus_carry_is_one_line_naming_both(
        processes, count, cpus, need):
    namespaces = tuple(f'/a{i}' for i in range(count))
    line = crowding(UpOptions(processes=processes, namespaces=namespaces), cpus)
    mode = '--processes' if processes else '--composed'
    named = f'{count} actuator' + ('s' if count > 1 else '')
    assert line.startswith(f'warning: {mode} with {named} needs about {need:.1f} CPUs '
                           f'in real time (recorder included) and this process may use {cpus}:')


@pytest.mark.parametrize('processes, count, cpus, lockstep', [
    (True, 1, 2, False), (False, 2, 2, False), (True, 2, 2, True), (True, 2, 3, False)])
def test_actuators_the_cpus_carry_or_lock_step_say_nothing(processes, count, cpus, lockstep):
    namespaces = tuple(f'/a{i}' for i in range(count))
    options = UpOptions(processes=processes, lockstep=lockstep, namespaces=namespaces)
    assert crowding(options, cpus) == ''


@pytest.mark.parametrize('text, value', [('auto', 'auto'), ('off', 'off'), ('3', 3)])
def test_rt_cpu_is_a_cpu_auto_or_off_and_anything_else_is_refused_by_name(text, value):
    assert rt_cpu(text) == value
    with pytest.raises(argparse.ArgumentTypeError, match="'one' is neither a CPU number"):
        rt_cpu('one')
