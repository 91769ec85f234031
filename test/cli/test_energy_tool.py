"""``vts energy``'s before/after lines: a rise is said as a rise."""

from vts_control.analysis.bag_energy import EnergyReport
from vts_control.cli.energy_tool import format_summary


def _report(before, after):
    row = {'peak_power': 1.0, 'oscillations': 10}
    return EnergyReport(period=0.625, convention='motor', enabled_at=5.0, summary={
        'before': {**row, 'mechanical': before[0], 'electrical': before[1]},
        'after': {**row, 'mechanical': after[0], 'electrical': after[1]}})


def test_a_loss_aware_run_says_the_mechanical_energy_rose_and_the_electrical_fell():
    lines = format_summary(_report((0.02, 10.36), (2.31, 5.53)))
    assert 'mechanical energy per oscillation raised by 11450.0 %' in lines
    assert 'electrical energy per oscillation reduced by 46.6 %' in lines


def test_the_switch_is_placed_in_the_bag_and_its_absence_said():
    report = _report((0.4, 1.0), (0.02, 0.4))
    report.enabled_at, report.first_state = 1798194622.5, 1798194610.25
    assert format_summary(report)[0].endswith(
        'adaptation enabled at 1798194622.5 s (12.25 s after the first joint state)')
    report.enabled_at, report.summary = None, {}
    assert format_summary(report)[0].endswith('adaptation enabled at - s (no switch in the bag)')


def test_a_bag_without_electrical_figures_says_so_instead_of_nan_percent():
    lines = format_summary(_report((0.4, float('nan')), (0.02, float('nan'))))
    assert 'mechanical energy per oscillation reduced by 95.0 %' in lines
    assert 'electrical energy per oscillation: not in the bag' in lines
    assert not any('nan %' in line for line in lines)
