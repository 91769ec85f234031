"""``vts gains``: the designed gains and closed-loop poles, and its bad-input behaviour."""

import json

import pytest
from vts_children import vts_run


def vts(*args):
    return vts_run('gains', *args)


def test_gains_prints_the_poles_of_the_law_and_the_hold_with_and_without_margin():
    result = vts('--stiffness', '70.8', '--delay', '1e-3', '--json')
    assert result.returncode == 0, result.stderr
    report = json.loads(result.stdout)
    assert report['mode'] == 'observer' and set(report['feedback']) == {
        'link_angle', 'link_velocity', 'drive_angle', 'drive_velocity'}
    loops = {(loop['loop'], loop['plant_delay']): loop for loop in report['loops']}
    assert set(loops) == {('observer law', 1e-3), ('damped hold', 1e-3),
                          ('observer law', 2e-3), ('damped hold', 2e-3)}
    poles = loops[('observer law', 1e-3)]['poles']
    assert any(f == pytest.approx(1.5, rel=1e-2) and z == pytest.approx(0.9, rel=1e-2)
               for _, f, z in poles)
    assert all(loop['spectral_radius'] < 1.0 for loop in report['loops'])
    text = vts('--stiffness', '70.8', '--mode', 'classic')
    assert text.returncode == 0 and 'classic law, commands 1 ms late: max |z|' in text.stdout


@pytest.mark.parametrize('args, message', [
    (('--stiffness', '500'), 'stiffness 500 N*m/rad is outside the rod range [37.5, 375]'),
    (('--delay=-1e-3',), 'delay -0.001 s is outside the allowed range [0, 0.1] s'),
    (('--delay', 'nan'), "'nan' is not finite"),
])
def test_bad_input_is_one_line_and_exit_2(args, message):
    result = vts(*args)
    assert result.returncode == 2
    assert message in result.stderr and len(result.stderr.strip().splitlines()) == 1


def test_the_gains_of_a_params_file_are_the_ones_checked(tmp_path):
    # --params read the model and the rod only: the file's gains were never the ones shown
    params = tmp_path / 'gains.yaml'
    params.write_text('/**:\n  ros__parameters:\n    rod: {torsional_rigidity: 15.0}\n'
                      '/vts/link_controller:\n  ros__parameters:\n    gains:\n'
                      '      mode: classic\n    gains.drive_bandwidth: 30.0\n')
    result = vts('--stiffness', '37.5', '--params', str(params), '--json')
    assert result.returncode == 0, result.stderr
    report = json.loads(result.stdout)
    assert report['mode'] == 'classic'
    assert any(loop['spectral_radius'] >= 1.0 for loop in report['loops'])   # 30 Hz: unstable
    params.write_text('/**:\n  ros__parameters:\n    gains: {drive_bandwith: 12.0}\n')
    result = vts('--params', str(params))
    assert result.returncode == 2 and 'gains.drive_bandwith' in result.stderr
    assert len(result.stderr.strip().splitlines()) == 1
