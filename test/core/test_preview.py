"""Previews: refusals naming value and limit, and when a planned tone takes over."""

import math

import numpy as np
import pytest
from tone_references import multisine

from vts_control.core.errors import PreviewError
from vts_control.core.parameters import ModelParameters, RodParameters
from vts_control.core.preview import check_preview, PlannedReference, takeovers
from vts_control.core.reference_generator import ReferenceGenerator
from vts_control.core.stiffness_schedule import StiffnessScheduler
from vts_control.core.tone_estimation import Tone, ToneEstimate
from vts_control.core.trajectory_commands import parse_multisine

SINE = tuple(0.1 * math.sin(2 * math.pi * 1.6 * t) for t in np.arange(0, 3.0, 0.01))
TIMES = tuple(np.arange(0, 3.0, 0.01))
BAD = [
    (PlannedReference(tones=((math.nan, 0.1),), start=1.0), 'tones[0].frequency = nan',
     'finite'),
    (PlannedReference(tones=((-1.6, 0.1),), start=1.0), 'tones[0].frequency = -1.6',
     '[0.2, 20] Hz'),
    (PlannedReference(tones=((250.0, 0.1),), start=1.0), 'tones[0].frequency = 250.0',
     '[0.2, 20] Hz'),
    (PlannedReference(tones=((1.6, -0.1),), start=1.0), 'tones[0].amplitude = -0.1', '>= 0'),
    (PlannedReference(tones=((1.6, 0.1),)), 'start = nan', 'finite'),
    (PlannedReference(tones=((1.6, 0.1),), start=1.0, ramp=-1.0), 'ramp = -1.0', '[0, 60] s'),
    (PlannedReference(TIMES[:1], SINE[:1]), 'points', 'at least 2'),
    (PlannedReference(TIMES, SINE[:-1]), 'points', 'as many positions as times'),
    (PlannedReference(TIMES[:10] + (math.nan,), SINE[:11]), 'times[10] = nan', 'finite'),
    (PlannedReference(TIMES, SINE[:5] + (math.inf,) + SINE[6:]), 'positions[5] = inf',
     'finite'),
    (PlannedReference(TIMES[:5] + TIMES[4:], SINE[:5] + SINE[4:]), 'times[5] - times[4] = 0.0',
     '(0, 0.02] s'),
    (PlannedReference(TIMES[::4], SINE[::4]), 'times[1] - times[0] = 0.04', '(0, 0.02] s'),
    (PlannedReference(TIMES[:30], SINE[:30]), 'horizon = 0.29', 'at least 0.5 s'),
    (PlannedReference(TIMES[:80], tuple(0.1 * math.sin(2 * math.pi * 1.0 * t)
                                        for t in TIMES[:80])), 'horizon = 0.79',
     'periods of the 1 Hz tone'),
]


@pytest.mark.parametrize('plan, value, limit', BAD)
def test_unusable_previews_are_refused_naming_the_value_and_the_limit(plan, value, limit):
    with pytest.raises(PreviewError) as error:
        takeovers(plan)
    assert value in str(error.value) and limit in str(error.value)


def test_a_refused_preview_keeps_the_last_good_target():
    model, rod = ModelParameters(), RodParameters()
    scheduler = StiffnessScheduler(model, rod)
    scheduler.command(0.0, 15.0 / 56.3)
    tone = Tone(1.6, math.radians(7), 0.0, 1.0)
    assert scheduler.on_estimate(ToneEstimate(tone, 1.0, 'ok'), 0.0).move
    good = scheduler.target
    scheduler.on_preview(PlannedReference(tones=((2.0, 0.12),), start=5.0, ramp=1.0), 1.0)
    pending = list(scheduler.pending)
    assert pending and pending[0].arrival == pytest.approx(5.5, abs=0.01)   # 7 deg vs 0.12 rad
    for plan, _, _ in BAD:
        with pytest.raises(PreviewError):
            scheduler.on_preview(plan, 2.0)
    assert scheduler.target is good and scheduler.pending == pending
    assert scheduler.setpoint(2.0) == pytest.approx(good.bearing_position)


def test_exact_tones_take_over_where_the_new_motion_outweighs_the_old():
    equal = takeovers(PlannedReference(tones=((1.4, 0.12), (2.8, 0.01)), start=8.0, ramp=1.0))
    assert equal[0].time == pytest.approx(8.5) and equal[0].tone.frequency == 1.4
    weaker = takeovers(PlannedReference(tones=((1.4, 0.06),), start=8.0, ramp=1.0),
                       Tone(2.0, 0.12, 0.0, 1.0))
    assert 8.5 < weaker[0].time < 9.0          # a weaker new motion takes over later


def planned(events, now, lookback=1.0, horizon=3.0, rate=100.0):
    """Points the link controller would plan at ``now`` (its piece, 1 s back, 3 s ahead)."""
    generator = ReferenceGenerator()
    generator.start((0.0,) * 5, 0.0)
    for t, document in events:
        generator.apply(parse_multisine(document), t)
    times = now - lookback + np.arange(int((lookback + horizon) * rate) + 1) / rate
    return PlannedReference(tuple(times), tuple(generator.piece.derivatives(float(t))[0]
                                                for t in times))


@pytest.mark.parametrize('f1, f2', [(2.0, 1.4), (1.6, 2.0), (1.4, 2.5)])
def test_planned_points_give_the_coming_tone_and_its_takeover(f1, f2):
    events = [(0.0, multisine([(7, f1)])), (7.0, multisine([(7, f2)], start=8.0))]
    found = takeovers(planned(events, 7.5))
    assert found[0].tone.frequency == pytest.approx(f1, rel=1e-4)
    assert found[-1].tone.frequency == pytest.approx(f2, rel=1e-4)
    assert found[-1].time == pytest.approx(8.5, abs=0.02)
    steady = takeovers(planned(events, 9.5))
    assert len(steady) == 1 and steady[0].tone.frequency == pytest.approx(f2, rel=1e-4)


def test_a_planned_sweep_gives_its_tone_every_tenth_of_a_second():
    times = np.arange(0.0, 4.0, 0.01)
    positions = 0.12 * np.sin(2 * math.pi * (1.5 * times + 0.5 * 0.04 * times ** 2))
    found = takeovers(check_preview(PlannedReference(tuple(times), tuple(positions))))
    assert len(found) >= 20
    for takeover in found:
        assert takeover.tone.frequency == pytest.approx(1.5 + 0.04 * takeover.time, rel=1e-3)


@pytest.mark.parametrize('moving', [3.0, 0.3], ids=['long motion', 'short motion'])
def test_a_plan_that_ends_still_gives_its_motion_then_no_motion(moving):
    times = np.arange(0.0, 4.0, 0.02)
    positions = np.where(times <= moving, 0.12 * np.sin(2 * math.pi * 2.0 * times), 0.0)
    present = Tone(1.8, 0.12, math.nan, 1.0)
    found = takeovers(PlannedReference(tuple(times), tuple(positions)), present)
    assert found[-1].tone is None and found[-1].time == pytest.approx(moving, abs=0.021)
    # the motion before the stop: fitted when it spans enough of the plan, else the present
    expected = 2.0 if moving >= 0.5 else present.frequency
    assert found[0].tone.frequency == pytest.approx(expected, rel=1e-4)


def test_a_plan_that_blends_into_a_sweep_gives_the_sweep_from_where_it_begins():
    times = np.arange(0.0, 4.0, 0.01)
    sweep = 0.12 * np.sin(2 * math.pi * (1.5 * times + 0.5 * 0.04 * times ** 2))
    old = 0.12 * np.cos(2 * math.pi * 1.5 * times)
    s = np.clip((times - 0.5) / 0.5, 0.0, 1.0)
    found = takeovers(PlannedReference(tuple(times), tuple((1 - s) * old + s * sweep)))
    assert found[0].time >= 1.0 and found[-1].time >= 3.0
    for takeover in found:
        assert takeover.tone.frequency == pytest.approx(1.5 + 0.04 * takeover.time, rel=1e-3)


def test_a_plan_that_ends_soon_after_a_blend_gives_the_motion_it_ends_in():
    times = np.arange(0.0, 3.2, 0.02)      # 1.2 s after the blend: under two periods
    s = np.clip(times - 1.0, 0.0, 1.0)
    positions = 0.12 * ((1 - s) * np.sin(2 * math.pi * 1.3 * times)
                        + s * np.cos(2 * math.pi * 1.3 * times))
    found = takeovers(PlannedReference(tuple(times), tuple(positions)))
    assert found[-1].tone.frequency == pytest.approx(1.3, rel=1e-4)


def sweep_then(times, end, tail):
    """
    Return 0.12 rad sweeping 1.5 Hz + 0.1 Hz/s until ``end`` s, then ``tail``.

    ``tail``: 'fade' (1 s, to a stop) or 'hold' (its last frequency); the phase is continuous.
    """
    frequency = 1.5 + 0.1 * np.minimum(times, end)
    phase = 2 * math.pi * np.concatenate([[0.0], np.cumsum(frequency[:-1]) * 0.01])
    envelope = np.clip(end + 1.0 - times, 0.0, 1.0) if tail == 'fade' else 1.0
    return 0.12 * envelope * np.sin(phase)


@pytest.mark.parametrize('last', [4.5, 3.5], ids=['ends still', 'ends inside the fade'])
def test_a_sweep_that_fades_out_is_followed_up_to_its_fade(last):
    times = np.arange(0.0, last + 1e-9, 0.01)
    found = takeovers(PlannedReference(tuple(times), tuple(sweep_then(times, 3.0, 'fade'))),
                      Tone(1.5, 0.12, math.nan, 1.0))
    tones = [takeover for takeover in found if takeover.tone is not None]
    # the sweep's tones up to the fade (the present tone, 1.5 Hz, would hold before)
    assert len(tones) >= 5 and tones[-1].time >= 1.8
    for takeover in tones:
        assert takeover.tone.frequency == pytest.approx(1.5 + 0.1 * takeover.time, rel=2e-3)
    if last > 4.0:
        assert found[-1].tone is None and found[-1].time == pytest.approx(4.0, abs=0.011)


def test_a_sweep_into_a_held_tone_is_followed_until_the_tone_holds():
    times = np.arange(0.0, 4.0, 0.01)
    found = takeovers(PlannedReference(tuple(times), tuple(sweep_then(times, 2.5, 'hold'))),
                      Tone(1.5, 0.12, math.nan, 1.0))
    assert found[-1].tone.frequency == pytest.approx(1.75, rel=1e-3)
    assert found[-1].time == pytest.approx(2.5, abs=0.1)
    # the sweep's tones before it (not a blend from the present tone to the held one)
    assert len(found) >= 10
    for takeover in found[:-1]:
        assert takeover.tone.frequency == pytest.approx(1.5 + 0.1 * takeover.time, rel=2e-3)
