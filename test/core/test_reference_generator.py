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


DUAL_2_4 = '{"components": [{"amplitude_deg": 5, "frequency": 1.6}, ' \
           '{"amplitude_deg": 5, "frequency": 2.4}], "start": 0.0}'


def dual_2_4(t):
    """Return q..q4 of 5 deg at 1.6 Hz plus 5 deg at 2.4 Hz (not a paper figure) at t."""
    return tuple(a + b for a, b in zip(tone(t), tone(t, omega=OMEGA * 1.5)))


def estimated(motion, velocity=1.0, snap=1.0):
    """Return ``motion`` as one state measures it: velocity and snap scaled."""
    q, v, a, j, s = motion
    return (q, velocity * v, a, j, snap * s)


@pytest.mark.parametrize('at', [0.3, 0.45, 0.6, 0.77])
def test_a_link_still_on_its_trajectory_rejoins_it(at):
    # a restart in lock-step: the command is there at the first state, and the link is on
    # it; one state's snap is off by the drive's friction (8 % in a real restart). A fitted
    # tone continued that state and blended into the dual sine: 1.5-2.2x the steady torque
    generator = ReferenceGenerator()
    measured = estimated(dual_2_4(at), velocity=1.01, snap=0.92)
    generator.start(measured, at)
    generator.apply(parse_multisine(DUAL_2_4), at)
    assert generator.derivatives(at)[:2] == pytest.approx(measured[:2], abs=1e-12)
    for t in (at + 0.01, at + 0.2, at + 0.5, at + 0.9):
        error = [r - f for r, f in zip(generator.derivatives(t), dual_2_4(t))]
        assert abs(error[0]) <= abs(0.01 * measured[1]) * 1.0 + 1e-9   # the velocity's offset
        assert abs(error[2]) <= 1.0                                    # REJOIN_ACCELERATION
    assert generator.derivatives(at + 1.5) == pytest.approx(dual_2_4(at + 1.5), abs=1e-9)


def test_the_refit_rejoins_again_from_the_better_velocity():
    generator = ReferenceGenerator()
    generator.start(estimated(dual_2_4(0.5), velocity=1.06), 0.5)
    generator.apply(parse_multisine(DUAL_2_4), 0.5)
    assert generator.restart(dual_2_4(0.52), 0.52)
    assert generator.derivatives(0.52) == pytest.approx(dual_2_4(0.52), abs=1e-9)
    assert not generator.restart(dual_2_4(0.54), 0.54)          # once per start


def test_a_link_off_its_trajectory_blends_into_it():
    # half the amplitude (a real-time restart, the drive held while the process came back):
    # the reference continues the measured motion, acceleration included, and blends
    generator = ReferenceGenerator()
    measured = tuple(0.5 * x for x in tone(0.3))
    generator.start(measured, 0.3)
    generator.apply(parse_multisine('{"components": [{"amplitude_deg": 5, "frequency": 1.6}],'
                                    ' "start": 0.0}'), 0.3)
    assert generator.derivatives(0.3) == pytest.approx(measured, abs=1e-9)
    assert generator.derivatives(1.4) == pytest.approx(tone(1.4), abs=1e-9)


@pytest.mark.parametrize('document, motion', [
    ('{"components": [{"amplitude_deg": 5, "frequency": 1.6}], "start": 0.0, "ramp": 0.1}',
     tone), (DUAL_2_4, dual_2_4)], ids=['one tone', 'dual sine 1.6 + 2.4 Hz'])
def test_a_reentry_starts_at_the_measured_state_and_settles_onto_the_trajectory(
        document, motion):
    # after a 50 ms stall the drive ran on the held torque: the link's velocity, twist
    # (qdd) and twist rate (q3, the drive's velocity) are off the trajectory. Taking the
    # trajectory's qdd and q3 at once stepped the drive's reference (1.39x the steady peak
    # in the dual sine, bench/bench_restarts.py); the reference starts at all four
    generator = ReferenceGenerator()
    generator.start(motion(0.0), 0.0)
    generator.apply(parse_multisine(document), 0.0)
    generator.derivatives(2.0)
    q, v, a, j, s = motion(2.05)
    measured = (q + 1e-3, v + 0.02, a + 0.8, j + 5.0, s + 40.0)
    generator.reenter(measured, 2.05)
    assert generator.derivatives(2.05)[:4] == pytest.approx(measured[:4], abs=1e-9)
    assert generator.commanded(2.06) == pytest.approx(motion(2.06), abs=1e-9)
    settled = 2.05 + generator.piece.duration
    assert settled <= 2.05 + 2.0
    assert generator.derivatives(settled + 0.01) == pytest.approx(motion(settled + 0.01),
                                                                  abs=1e-9)
    # on the way it stays near the trajectory: within the offset and a few tenths of a degree
    off = max(abs(generator.derivatives(t)[0] - motion(t)[0])
              for t in (2.05 + (settled - 2.05) * k / 50.0 for k in range(51)))
    assert off <= 1e-3 + math.radians(0.3)


#: one state of a drive pushing a link still at rest (q..q4 from eq. (1); traced 76 ms into
#: a blend from rest in a real-time run): no tone fits it
PUSHED = (0.0, 5.6e-4, 0.0608, 4.19, 167.0)
DUAL_FROM_REST = '{"components": [{"amplitude_deg": 5, "frequency": 1.6}, ' \
                 '{"amplitude_deg": 2.5, "frequency": 0.8}]}'


def test_a_stop_out_of_a_motion_no_tone_fits_stays_where_it_began():
    # the polynomial that matched this snap over the 4 s fade swung out 1,600 deg
    generator = ReferenceGenerator()
    generator.start(PUSHED, 0.0)
    assert generator.derivatives(0.0) == pytest.approx(PUSHED, abs=1e-9)     # bumpless
    times = [0.01 * i for i in range(501)]
    assert max(abs(generator.derivatives(t)[0]) for t in times) < math.radians(1.0)
    assert generator.derivatives(5.0)[1:] == (0.0, 0.0, 0.0, 0.0)


def test_a_start_plans_no_tone_beyond_the_position_a_command_may_ask_for():
    # a link starting to move fits a tone of 0.1 Hz about 74 deg: its fade went to 77 deg
    generator = ReferenceGenerator()
    generator.start((0.0, 0.1, 0.5, 0.0, -0.2), 0.0)
    assert max(abs(generator.derivatives(0.01 * i)[0]) for i in range(801)) < math.radians(5.0)


@pytest.mark.parametrize('document', [
    '{"components": [{"amplitude_deg": 5, "frequency": 1.6}]}', DUAL_FROM_REST],
    ids=['one tone', 'dual sine'])
def test_a_gap_early_in_a_blend_from_rest_settles_onto_the_blend(document):
    # 15 lost states 76 ms into the blend (real time beside a CPU hog): the link had barely
    # moved, so it was not on the multisine and no tone fitted; the stop out of the measured
    # motion then ran the link to the 62 deg limit. It was on the blend, and settles onto it
    # from the drive's measured push (the jerk), never leaving it by more than 0.05 deg
    generator = ReferenceGenerator()
    generator.start((0.0,) * 5, 0.0)
    generator.apply(parse_multisine(document), 0.0)
    blend = copy.deepcopy(generator)
    at = 0.076
    q, v, a, _, _ = generator.derivatives(at)
    generator.reenter((q, v, a, PUSHED[3], PUSHED[4]), at)
    assert generator.derivatives(at)[:4] == pytest.approx((q, v, a, PUSHED[3]), abs=1e-9)
    settled = at + generator.piece.duration
    for t in [at + 0.01 * i for i in range(301)]:
        assert generator.commanded(t) == pytest.approx(blend.commanded(t), abs=1e-9)
        ours, blended = generator.derivatives(t), blend.derivatives(t)
        assert abs(ours[0] - blended[0]) <= math.radians(0.05)
        if t >= settled:
            assert ours == pytest.approx(blended, abs=1e-9)


def depth(piece):
    """Return how many pieces are nested in ``piece`` (1 for a plain one)."""
    inner = [getattr(piece, name) for name in ('old', 'new', 'piece') if hasattr(piece, name)]
    return 1 + max((depth(p) for p in inner), default=0)


def test_a_re_entry_at_every_state_keeps_the_reference_flat():
    # gains.gap_limit below the period: every state re-enters. Each rejoin of the tracked
    # piece nested it once more, and a blend evaluates both of its pieces, so the cost of a
    # step doubled with each state (a lock-step run stalled within a simulated second)
    generator = ReferenceGenerator()
    generator.start((0.0,) * 5, 0.0)
    generator.apply(parse_multisine(DUAL_FROM_REST), 0.0)
    blend = copy.deepcopy(generator)
    first = None
    for step in range(1, 301):
        t = 1e-3 * step
        generator.reenter(generator.derivatives(t), t)
        first = first or depth(generator.piece)
        assert depth(generator.piece) == first, f'nested deeper at state {step}'
    assert generator.derivatives(0.3) == pytest.approx(blend.derivatives(0.3), abs=1e-9)


def test_a_second_gap_in_a_re_entry_leaves_the_commanded_motion_alone():
    # the tone estimator and the preview see the command, not the controller's transient
    # out of the measured motion: rejoining that transient made it the commanded motion
    generator = ReferenceGenerator()
    generator.start((0.0,) * 5, 0.0)
    generator.apply(parse_multisine(DUAL_FROM_REST), 0.0)
    generator.derivatives(1.5)
    generator.reenter((0.05, 0.0, 0.0, 0.0, 0.0), 1.5)          # off everything: blends back
    generator.reenter(generator.derivatives(1.6), 1.6)          # on that blend: rejoins it
    assert generator.commanded(1.7) == pytest.approx(generator.target.derivatives(1.7),
                                                     abs=1e-12)
