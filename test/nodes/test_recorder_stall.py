"""A recorder stopped for 2.5 s (SIGSTOP) in a real-time graph catches up: the bag is gapless."""

import os
import re
import signal
import time

from diagnostic_msgs.msg import DiagnosticArray
import numpy as np
import pytest
from ros_harness import RosHarness
from vts_children import read_until, vts_child, vts_env

from vts_control.bag.reader import read_joint_topics

SIM = '/vts/vts_sim_node'


def _periods(messages):
    """Return the simulator's newest count of periods (0: none reported yet)."""
    for array in reversed(messages):
        for status in array.status:
            if status.name == SIM:
                values = {v.key: v.value for v in status.values}
                if 'periods' in values:
                    return int(values['periods'])
    return 0


def _wait_periods(probe, count):
    assert probe.wait_for(lambda m: _periods(m) >= count, timeout=60.0), (
        f'the simulator did not reach {count} periods (at {_periods(probe.messages)})')
    return _periods(probe.messages)


def _recorded(recorder, count, lines):
    """Read the recorder's lines until it says it recorded ``count`` messages or more."""
    while True:
        line = read_until(recorder.stdout, 'recorded ', lines)
        assert line, ''.join(lines)
        match = re.search(r'recorded (\d+) messages', line)
        if match and int(match.group(1)) >= count:
            return time.monotonic()


@pytest.mark.exclusive          # real time: alone, after the parallel part
def test_a_recorder_stopped_for_2500_states_loses_none(tmp_path):
    # the simulator's writers keep 5 s of states and the recorder's readers as many: with
    # 1 s each, a recorder stopped 2.5 s lost 464 states in a row
    with RosHarness() as ros:
        env = vts_env(ros.domain_id)
        diagnostics = ros.probe(DiagnosticArray, '/diagnostics')
        bag = tmp_path / 'run'
        up = vts_child('up', '--processes', env=env)
        recorder = None
        lines = []
        try:
            assert read_until(up.stdout, 'clock started', lines), ''.join(lines)
            recorder = vts_child('record', str(bag), '--report-every', '1000', env=env)
            # its rate of every topic together (messages/s), once each has appeared
            begun = _recorded(recorder, 3000, lines)
            at_8000 = _recorded(recorder, 8000, lines)
            rate = 5000 / (at_8000 - begun)
            start = _wait_periods(diagnostics, 1)
            os.kill(recorder.pid, signal.SIGSTOP)
            _wait_periods(diagnostics, start + 2500)
            os.kill(recorder.pid, signal.SIGCONT)
            # caught up, however long it takes: all it would have recorded by 1.5 s after
            # the stop ended (once a fixed 4 s was not enough: 3,665 states in the bag)
            _recorded(recorder, 8000 + rate * (time.monotonic() + 1.5 - at_8000), lines)
        finally:
            if recorder is not None:
                os.kill(recorder.pid, signal.SIGCONT)
                recorder.send_signal(signal.SIGINT)
                recorder.communicate(timeout=90)
            up.send_signal(signal.SIGINT)
            up.communicate(timeout=60)
    stamps = np.round(read_joint_topics(bag)['joint_states'][0] * 1e3).astype(np.int64)
    steps = np.diff(stamps)
    assert stamps.size > 5000
    assert steps.max() == 1, (f'{int(np.sum(steps[steps > 1] - 1))} states missing in '
                              f'{int(np.count_nonzero(steps > 1))} gaps, the longest '
                              f'{int(steps.max())} ms')
