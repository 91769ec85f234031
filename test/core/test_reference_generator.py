"""The reference generator's start out of a measured motion, and its start again (pure Python)."""

import copy
import math

import pytest
from vts_control.core.reference_generator import ReferenceGenerator
from vts_control.core.trajectory import sine_derivatives
from vts_control.core.trajectory_commands import parse_multisine

OMEGA = 2.0 * math.pi * 1.6


def tone(t, amplitude=math.radians(5.0), omega=OMEGA):
    """Return q..q4 of a sine at t."""
    return tuple(sine_derivatives(amplitude, omega, omega * t))


def dual(t):
    """Return q..q4 of 10 deg at 1.6 Hz plus 5 deg at 0.8 Hz (Figure 7) at t."""
    return tuple(a + b for a, b in zip(tone(t, math.radians(10.0)),
                                       tone(t, math.radians(5.0), OMEGA / 2.0)))


def test_a_start_continues_the_measured_motion_exactly():
    generator = ReferenceGenerator()
    generator.start(tone(0.3), 0.3)
    assert generator.derivatives(0.3)[:3] == pytest.approx(tone(0.3)[:3], abs=1e-12)


def test_a_start_out_of_one_tone_begins_again_from_the_better_measurement():
    generator = ReferenceGenerator()
    measured = tone(0.3)
    generator.start((measured[0], 1.06 * measured[1]) + measured[2:], 0.3)   # 6 % off
    assert generator.restart(tone(0.32), 0.32)
    assert generator.derivatives(0.32)[:3] == pytest.approx(tone(0.32)[:3], abs=1e-9)
    assert not generator.restart(tone(0.34), 0.34)            # once per start


@pytest.mark.parametrize('start', [0.6, 0.95])
def test_a_fit_at_another_frequency_does_not_replace_the_start(start):
    # at these phases one tone's fit of the dual sine moves by 6-9 % in 20 ms (and the
    # noisy fits in closed loop by 10-27 % at most phases): no switch between them
    generator = ReferenceGenerator()
    generator.start(dual(start), start)
    later = start + 0.02
    before = generator.derivatives(later)
    assert not generator.restart(dual(later), later)
    assert generator.derivatives(later) == before


def test_a_fit_at_the_same_frequency_replaces_the_start_of_a_dual_sine():
    generator = ReferenceGenerator()
    generator.start(dual(0.5), 0.5)
    assert generator.restart(dual(0.52), 0.52)
    assert generator.derivatives(0.52)[:3] == pytest.approx(dual(0.52)[:3], abs=1e-9)


def test_a_command_given_during_the_window_still_blends_in():
    generator = ReferenceGenerator()
    generator.start(tone(0.3), 0.3)
    command = parse_multisine('{"components": [{"amplitude_deg": 5, "frequency": 1.6}]}')
    generator.apply(command, 0.31)
    assert generator.restart(tone(0.32), 0.32)
    assert generator.description == 'multisine'
    end = 0.31 + command.ramp
    assert generator.derivatives(end + 0.5) == pytest.approx(tone(end + 0.5 - 0.31), abs=1e-9)


def test_a_command_that_has_taken_over_is_kept():
    # a multisine with a duration is itself a blend into a hold; once its blend in is over,
    # starting again would bring back the fading start and lose the command
    generator = ReferenceGenerator()
    generator.start(tone(0.3), 0.3)
    generator.apply(parse_multisine('{"components": [{"amplitude_deg": 10, "frequency": 0.5}],'
                                    ' "ramp": 0.01, "duration": 10}'), 0.305)
    generator.derivatives(0.316)               # as each state does: the blend in is over
    untouched = copy.deepcopy(generator)        # (evaluating drops finished blends)
    before = [untouched.derivatives(t) for t in (0.32, 1.0, 5.0)]
    assert not generator.restart(tone(0.32), 0.32)
    assert [generator.derivatives(t) for t in (0.32, 1.0, 5.0)] == before


def test_two_commands_in_the_window_are_both_kept():
    generator = ReferenceGenerator()
    generator.start(tone(0.3), 0.3)
    for at, frequency in ((0.305, 0.5), (0.31, 0.8)):
        generator.apply(parse_multisine(
            f'{{"components": [{{"amplitude_deg": 5, "frequency": {frequency}}}]}}'), at)
    untouched = copy.deepcopy(generator)
    before = [untouched.derivatives(t) for t in (0.32, 0.8, 1.5)]
    assert not generator.restart(tone(0.32), 0.32)
    assert [generator.derivatives(t) for t in (0.32, 0.8, 1.5)] == before


def test_a_multisine_with_a_duration_and_no_ramp_runs_until_its_end():
    generator = ReferenceGenerator()
    generator.start((0.0, 0.0, 0.0, 0.0, 0.0), 0.0)
    generator.apply(parse_multisine('{"components": [{"amplitude_deg": 10, "frequency": 0.5}],'
                                    ' "ramp": 0, "duration": 10}'), 0.0)
    q = generator.derivatives(0.5)[0]
    assert q == pytest.approx(math.radians(10.0) * math.sin(math.pi * 0.5))
    assert generator.derivatives(20.0)[1:] == (0.0, 0.0, 0.0, 0.0)
