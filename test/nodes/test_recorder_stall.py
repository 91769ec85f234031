"""A recorder stopped for 2.5 s (SIGSTOP) in a real-time graph catches up: the bag is gapless."""

import os
import signal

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
            assert read_until(recorder.stdout, 'recorded 1000 messages', lines), ''.join(lines)
            start = _wait_periods(diagnostics, 1)
            os.kill(recorder.pid, signal.SIGSTOP)
            stopped = _wait_periods(diagnostics, start + 2500)
            os.kill(recorder.pid, signal.SIGCONT)
            _wait_periods(diagnostics, stopped + 4000)     # it catches up meanwhile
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
