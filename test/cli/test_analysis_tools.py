"""``vts map``, ``vts sweep`` and ``vts rod`` end to end, and their bad-input behaviour."""

import json

import numpy as np
import pytest
from vts_children import vts_run as vts


def test_map_writes_pngs_grid_and_summary(tmp_path):
    result = vts('map', '--k-min', '40', '--k-max', '200', '--k-step', '4', '--f-min', '1',
                 '--f-max', '3.5', '--f-step', '0.05', '--json', '--out', str(tmp_path))
    assert result.returncode == 0, result.stderr
    summary = json.loads(result.stdout)
    assert set(summary['cases']) == {'ideal', 'friction', 'electrical', 'all'}
    assert [row['frequency_hz'] for row in summary['cases']['all']] == [
        1.2, 1.6, 2.0, 2.5, 3.0, 3.5]
    row = summary['cases']['friction'][1]
    assert row['ratio_to_antiresonance'] == pytest.approx(1.0, abs=0.06)
    for case in summary['cases']:
        assert (tmp_path / f'energy_map_{case}.png').stat().st_size > 10000
    data = np.load(tmp_path / 'energy_map.npz')
    assert data['energy_all'].shape == (51, 41)
    assert '%' in result.stderr   # the progress bar


def test_sweep_reproduces_figure_11(tmp_path):
    result = vts('sweep', '--json', '--out', str(tmp_path))
    assert result.returncode == 0, result.stderr
    minima = {row['stiffness']: row for row in json.loads(result.stdout)['minima']}
    assert minima[75.0]['minimum_frequency_hz'] == pytest.approx(1.63, rel=0.01)
    assert minima[150.0]['minimum_frequency_hz'] == pytest.approx(2.17, rel=0.01)
    assert (tmp_path / 'sweep.png').exists()


def test_rod_writes_table_and_png(tmp_path):
    result = vts('rod', '--points', '5', '--json', '--out', str(tmp_path))
    assert result.returncode == 0, result.stderr
    rows = json.loads(result.stdout)['rows']
    assert rows[0]['stiffness_nm_per_rad'] == pytest.approx(375.0)
    assert rows[-1]['stiffness_nm_per_rad'] == pytest.approx(37.5)
    assert (tmp_path / 'rod_map.png').exists() and (tmp_path / 'rod_map.csv').exists()


@pytest.mark.parametrize('args, needle', [
    (['map', '--k-min', '100', '--k-max', '10'], 'inverted'),
    (['map', '--k-min', '-5'], '-5'),
    (['map', '--k-min', '0'], 'must be > 0'),
    (['map', '--f-step', '0'], 'step 0'),
    (['map', '--amplitude-deg', '0'], '(0, 90]'),
    (['map', '--amplitude-deg', 'nan'], "'nan'"),
    (['map', '--f-min', 'inf'], "'inf'"),
    (['map', '--cases', 'bogus'], 'bogus'),
    (['sweep', '--stiffness', '-1'], '-1'),
    (['sweep', '--f-min', '3', '--f-max', '1'], 'inverted'),
    (['rod', '--points', '1'], '[2, 10000]'),
])
def test_bad_input_exits_2_with_one_line(tmp_path, args, needle):
    result = vts(*args, '--out', str(tmp_path))
    assert result.returncode == 2
    lines = result.stderr.strip().splitlines()
    assert len(lines) == 1, result.stderr
    assert needle in lines[0]
    assert 'Traceback' not in result.stderr


@pytest.mark.parametrize('content, needle', [
    ('/**:\n  ros__parameters:\n    model:\n      link_inertia: -2.0\n', 'link_inertia'),
    ('/**: [unclosed\n', 'not valid YAML'),
    (None, 'cannot read'),
])
def test_bad_parameter_file_exits_2_naming_it(tmp_path, content, needle):
    path = tmp_path / 'params.yaml'
    if content is not None:
        path.write_text(content)
    result = vts('rod', '--params', str(path), '--out', str(tmp_path))
    assert result.returncode == 2
    assert len(result.stderr.strip().splitlines()) == 1
    assert needle in result.stderr


def test_every_tool_has_help():
    for tool in ('map', 'sweep', 'rod'):
        result = vts(tool, '--help')
        assert result.returncode == 0 and 'usage: vts ' + tool in result.stdout
