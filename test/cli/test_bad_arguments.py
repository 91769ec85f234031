"""Bad arguments of the graph and bag tools: status 2 and one line naming the value."""

import pytest
from vts_children import vts_env, vts_run


def _one_line(result, needle):
    assert result.returncode == 2, (result.stdout, result.stderr)
    lines = result.stderr.strip().splitlines()
    assert len(lines) == 1 and needle in lines[0], result.stderr
    assert 'Traceback' not in result.stderr


@pytest.mark.parametrize('args, needle', [
    (['send', 'sine', '--timeout', '0'], "'0' must be > 0"),          # answered "not up"
    (['reset', '--timeout', '-1'], "'-1' must be > 0"),
    (['calibrate', '--timeout', 'nan'], "'nan' is not finite"),      # 'nan s' at once
    (['calibrate', '--timeout', 'inf'], "'inf' is not finite"),      # an OverflowError
    (['map', '--samples', '0.5'], "'0.5' is not an integer"),        # ZeroDivisionError
    (['map', '--samples', '0'], '0 is outside [1, 4096]'),
    (['play', 'x', '--start', 'nan'], "'nan' is not finite"),         # played all at once
    (['up', '--restart', '1', '--duration', '1'], 'needs --processes'),   # ignored
    (['energy', 'x', '--period', '1e-6'], 'outside [0.05, 100] s'),   # hours of windows
])
def test_bad_argument_exits_2_with_one_line(args, needle, tmp_path):
    _one_line(vts_run(*args, env=vts_env(), cwd=tmp_path, timeout=60.0), needle)


def test_play_of_a_bag_that_does_not_read_exits_2_with_one_line(tmp_path):
    bag = tmp_path / 'cut'
    bag.mkdir()
    (bag / 'metadata.yaml').write_text('rosbag2_bagfile_information: {version: 1}\n')
    _one_line(vts_run('play', str(bag), env=vts_env(), timeout=60.0), 'cannot be read')


@pytest.mark.parametrize('content, needle', [
    ('times_s: [0.0, 1.0, 2.0]\npositions_deg: [0.0, 5.0]\n',
     '3 times_s and 2 positions_deg'),                                 # cut silently
    ('times_s: 5\npositions_deg: [0.0]\n', 'times_s must be a list'),  # a TypeError
    ('times_s: [0.0]\npositions_deg: [a]\n', 'positions_deg must be a list'),
    ('times_s: [0.0, .nan]\npositions_deg: [0.0, 1.0]\n', 'times_s must be a list'),
])
def test_a_sampled_trajectory_file_that_does_not_pair_up_exits_2_naming_it(
        tmp_path, content, needle):
    path = tmp_path / 'trajectory.yaml'
    path.write_text(content)
    _one_line(vts_run('send', 'file', str(path), '--timeout', '1', env=vts_env(),
                      timeout=60.0), needle)
