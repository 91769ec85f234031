"""``vts demo`` end to end (the Figure 6 scenario): bag, report, energies against the truth."""

import json
import os

import pytest
from ros_harness import next_domain_id
from vts_children import ROOT, vts_env, vts_run


def test_demo_runs_records_and_reports(tmp_path):
    result = vts_run('demo', '--out', str(tmp_path), '--scenario',
                     os.path.join(ROOT, 'config', 'scenarios', 'figure6.yaml'),
                     env=vts_env(next_domain_id()), timeout=300)
    assert result.returncode == 0, result.stdout[-2000:] + result.stderr[-2000:]
    assert 'sim time' in result.stdout                      # progress while it runs
    for name in ('report.md', 'run.png', 'energy.json', 'bag/metadata.yaml'):
        assert (tmp_path / name).exists(), name
    summary = json.loads((tmp_path / 'energy.json').read_text())['summary']
    before, after = summary['before'], summary['after']
    for row in (before, after):                             # measured vs ground truth
        assert row['mechanical'] == pytest.approx(row['true_mechanical'], rel=0.05)
        assert row['electrical'] == pytest.approx(row['true_electrical'], rel=0.05)
    assert after['mechanical'] <= 0.08                      # the paper's 0.08 J
    assert after['mechanical'] <= 0.2 * before['mechanical']
    text = (tmp_path / 'report.md').read_text()
    assert 'electrical' in text and 'mechanical energy per oscillation reduced by' in text
    assert 'electrical energy per oscillation reduced by' in text
    residual = text.split('drive torque command beyond 5 harmonics of the motion: ')[1]
    before, after = (float(part.split()[-1].rstrip(',')) for part in
                     residual.split(' N*m rms')[0].split(', '))
    assert 0.0 < after and 0.0 < before
    assert after == pytest.approx(summary['after']['torque_residual'], abs=5e-4)


SHORT_SCENARIO = """
name: short
description: 5 deg at 1.6 Hz, adaptation at 3 s, the dual sine at 4.5 s.
initial:
  stiffness: 56.3
duration: 6.0
events:
  - at: 0.05
    multisine: {components: [{amplitude_deg: 5, frequency: 1.6}], ramp: 1.0}
  - at: 3.0
    adaptation: true
  - at: 4.5
    multisine: {components: [{amplitude_deg: 5, frequency: 1.6},
                             {amplitude_deg: 2.5, frequency: 0.8}], ramp: 1.0}
"""


def _messages(bag):
    """Return {topic: [(log time, bytes)]} of every MCAP file of ``bag``."""
    from mcap.reader import make_reader
    messages = {}
    for path in sorted(bag.glob('*.mcap')):
        with open(path, 'rb') as stream:
            for _, channel, message in make_reader(stream).iter_messages():
                messages.setdefault(channel.topic, []).append((message.log_time, message.data))
    return messages


def test_demo_repeats_bit_for_bit_and_records_from_step_0(tmp_path):
    scenario = tmp_path / 'short.yaml'
    scenario.write_text(SHORT_SCENARIO)
    runs = []
    for name in ('first', 'second'):
        result = vts_run('demo', '--out', str(tmp_path / name), '--scenario', str(scenario),
                         env=vts_env(next_domain_id()), timeout=300)
        assert result.returncode == 0, result.stdout[-2000:] + result.stderr[-2000:]
        runs.append(_messages(tmp_path / name / 'bag'))
    first, second = runs
    # /diagnostics carries wall-clock rates; everything else is the simulation's data
    topics = sorted(t for t in first if t.startswith('/vts/'))
    assert set(topics) >= {'/vts/joint_states', '/vts/drive/command', '/vts/bearing/command',
                           '/vts/ground_truth', '/vts/link_reference',
                           '/vts/stiffness/state', '/vts/trajectory/multisine'}
    for topic in topics:
        assert first[topic] == second[topic], topic
    states = first['/vts/joint_states']
    assert len(states) == 6001 and states[0][0] == 0            # steps 0..6000, none missed
    assert len(first['/vts/trajectory/multisine']) == 2         # both events recorded


def _demo_error(tmp_path, stiffness):
    """Run a 1 s demo without events from ``stiffness``; return its one error line."""
    scenario = tmp_path / 'still.yaml'
    scenario.write_text(f'name: still\ndescription: no motion.\ninitial:\n'
                        f'  stiffness: {stiffness}\nduration: 1.0\nevents: []\n')
    result = vts_run('demo', '--out', str(tmp_path / 'out'), '--scenario', str(scenario),
                     env=vts_env(next_domain_id()), timeout=300)
    assert result.returncode == 2, result.stdout[-2000:] + result.stderr[-2000:]
    errors = [line for line in result.stderr.splitlines() if line.startswith('vts demo: error')]
    assert len(errors) == 1 and 'Traceback' not in result.stderr, result.stderr
    return errors[0]


def test_a_demo_whose_bag_has_no_tone_says_so_in_one_line(tmp_path):
    # no motion, so no dominant tone: the analysis after the run ended in a traceback
    assert 'cannot be analysed' in _demo_error(tmp_path, 56.3)
    assert (tmp_path / 'out' / 'bag' / 'metadata.yaml').exists()       # the run is kept


def test_the_starting_bearing_comes_from_the_simulated_rod_of_the_params(tmp_path):
    # it came from the default file's rod whatever --params said
    from vts_control.cli.demo_tool import graph_length
    params = tmp_path / 'rod.yaml'
    params.write_text('/**:\n  ros__parameters:\n    plant_rod:\n      torsional_rigidity: 20.0\n')
    assert graph_length(75.0, str(params)) == pytest.approx(20.0 / 75.0)
    assert graph_length(75.0) == pytest.approx(15.0 / 75.0)


def test_a_scenario_stiffness_the_rod_cannot_give_is_refused_in_one_line(tmp_path):
    assert 'initial stiffness 20 N*m/rad is outside' in _demo_error(tmp_path, 20)
