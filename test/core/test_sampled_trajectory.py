"""Sampled link trajectories: validation names the point and the field (pure Python)."""

import pytest
from vts_control.core.sampled_trajectory import parse_sampled
from vts_control.core.trajectory_commands import CommandRejected


def test_sampled_trajectory_checks():
    command = parse_sampled(['link'], [0.0, 1.0, 2.0], [0.0, 0.1, 0.0])
    assert command.times.tolist() == [0.0, 1.0, 2.0]
    for args, needle in (((['elbow'], [0, 1], [0, 0]), 'joint_names'),
                         ((['link'], [0, 1, 1], [0, 0, 0]), 'points[2].time_from_start'),
                         ((['link'], [0, 1], [0, 2.0]), 'points[1].positions'),
                         ((['link'], [0, 1], [0, float('nan')]), 'points[1].positions'),
                         ((['link'], [0], [0]), 'at least 2'),
                         ((['link'], [0, 0.01], [0, 0.5]), 'velocity')):
        with pytest.raises(CommandRejected, match=needle.replace('[', r'\[')):
            parse_sampled(*args)
