"""``vts demo`` end to end (the Figure 6 scenario): bag, report, energies against the truth."""

import json
import os
import subprocess
import sys

import pytest

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))


def test_demo_runs_records_and_reports(tmp_path):
    from ros_harness import next_domain_id
    env = {**os.environ, 'PYTHONPATH': ROOT, 'ROS_DOMAIN_ID': str(next_domain_id())}
    result = subprocess.run(
        [sys.executable, '-m', 'vts_control.cli.main', 'demo', '--out', str(tmp_path),
         '--scenario', os.path.join(ROOT, 'config', 'scenarios', 'figure6.yaml')],
        env=env, capture_output=True, text=True, timeout=300)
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
    assert 'reduced by' in (tmp_path / 'report.md').read_text()
