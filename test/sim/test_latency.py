"""The command-latency model: when a command takes effect, at sub-step resolution."""

from hypothesis import given, strategies as st
from vts_sim_node.latency import CommandSchedule

SUBSTEP = 1e-4


def test_one_period_delay_applies_command_k_over_the_next_period():
    schedule = CommandSchedule()
    schedule.push(0.0 + 1e-3, 5.0)              # answers state 0, one period of delay
    assert schedule.runs(0.0, 10, SUBSTEP) == [(10, 0.0)]
    assert schedule.runs(1e-3, 10, SUBSTEP) == [(10, 5.0)]


def test_a_fractional_delay_switches_inside_the_period():
    schedule = CommandSchedule(1.0)
    schedule.push(2.35e-3, 7.0)
    assert schedule.runs(2e-3, 10, SUBSTEP) == [(4, 1.0), (6, 7.0)]
    assert schedule.in_force == 7.0


def test_a_newer_command_supersedes_pending_ones_that_come_later():
    schedule = CommandSchedule()
    schedule.push(3e-3, 1.0)
    schedule.push(3.1e-3, 2.0)
    schedule.push(3e-3, 3.0)
    assert schedule.newest() == 3.0
    assert schedule.runs(3e-3, 10, SUBSTEP) == [(10, 3.0)]


@given(st.lists(st.tuples(st.integers(0, 40), st.floats(-80, 80)), max_size=20))
def test_runs_cover_the_period_and_follow_the_newest_command(commands):
    schedule = CommandSchedule()
    expected = [0.0] * 50
    for effect, value in sorted(commands, key=lambda c: c[0]):
        schedule.push(effect * SUBSTEP, value)
        for i in range(effect, 50):
            expected[i] = value
    got = []
    for period in range(5):
        for count, value in schedule.runs(period * 10 * SUBSTEP, 10, SUBSTEP):
            got += [value] * count
    assert got == expected
