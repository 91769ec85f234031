"""The wake-up latency held through the PM QoS file while a block runs, or one line why not."""

import os
import struct

import pytest
from vts_children import open_handles

from vts_control.nodes.cpu_latency import held_cpu_latency, MAX_US


def test_the_bound_is_written_as_a_native_32_bit_integer_and_held_until_the_block_ends(
        tmp_path):
    path, lines = tmp_path / 'cpu_dma_latency', []
    path.write_bytes(b'')
    with held_cpu_latency(0, lines.append, path=str(path)) as held:
        assert held
        assert path.read_bytes() == struct.pack('=i', 0)
        assert open_handles(os.getpid(), path) == 1    # the kernel keeps it while it is open
    assert open_handles(os.getpid(), path) == 0
    assert lines == [f'CPU wake-up latency held at 0 us ({path}) while the graph runs']


@pytest.mark.parametrize('value, why', [
    (-1, 'us is outside'), (MAX_US + 1, 'us is outside'), (True, 'is not a whole number of us in'),
    (2.5, 'is not a whole number of us in'), ('0', 'is not a whole number of us in')])
def test_a_bound_the_kernel_does_not_take_is_one_line_naming_it_and_nothing_is_written(
        tmp_path, value, why):
    path, lines, refused = tmp_path / 'cpu_dma_latency', [], []
    path.write_bytes(b'')
    with held_cpu_latency(value, lines.append, refused.append, path=str(path)) as held:
        assert not held
    assert path.read_bytes() == b''
    assert lines == [] and len(refused) == 1, (lines, refused)
    assert f'CPU wake-up latency {value!r} {why} [0, {MAX_US}]' in refused[0], refused
    assert refused[0].endswith('; idle CPUs sleep as the kernel chooses')


def test_a_file_this_process_may_not_write_is_one_line_and_the_block_runs(tmp_path):
    lines, ran = [], []
    with held_cpu_latency(0, lines.append, path=str(tmp_path)) as held:    # a directory
        ran.append(held)
    assert ran == [False]
    assert len(lines) == 1 and f'not held: {tmp_path}: Is a directory;' in lines[0], lines


def test_none_leaves_it_and_says_nothing(tmp_path):
    lines = []
    with held_cpu_latency(None, lines.append, path=str(tmp_path / 'absent')) as held:
        assert not held
    assert lines == [] and not (tmp_path / 'absent').exists()
