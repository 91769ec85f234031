"""Stamped tone trackers: lost states, blends, dual sines, chirps, the bound, the status."""

import math

import numpy as np
import pytest
from tone_references import frequencies, lost_states, multisine, reference, track

from vts_control.core.errors import ParameterError
from vts_control.core.resampling import StampedResampler
from vts_control.core.tone_fit import frequency_crb
from vts_control.core.tone_trackers import make_tracker, METHODS
from vts_control.core.tone_tracking import TrackerSettings


def test_resampler_takes_stamps_drops_bad_samples_and_restarts_after_a_gap():
    resampler = StampedResampler(200.0, 100, max_gap=0.1)
    for t in np.arange(0.0, 0.1, 0.001):
        resampler.push(t, 2.0 * t)
    resampler.push(0.05, 1.0)                    # out of order
    resampler.push(0.1005, math.nan)             # not finite
    times, values = resampler.window(100)
    assert np.allclose(values, 2.0 * times) and times[-1] == pytest.approx(0.095)
    assert resampler.dropped == {'non_finite': 1, 'out_of_order': 1}
    resampler.push(0.5, 0.0)                     # a 0.4 s gap is not bridged
    assert resampler.gaps == 1 and resampler.size == 1
    with pytest.raises(ParameterError, match='max_gap'):
        StampedResampler(200.0, 10, max_gap=0.001)
    with pytest.raises(ParameterError, match='method'):
        make_tracker('fft')
    # a band beyond the grid's Nyquist frequency was taken (rate 20 Hz, 20 Hz tones)
    with pytest.raises(ParameterError, match='max_frequency = 20.0 is invalid: must be below '
                                             'rate / 2 = 10 Hz'):
        TrackerSettings(rate=20.0)


@pytest.mark.parametrize('method', METHODS)
def test_lost_and_jittered_states_do_not_bias_the_frequency(method):
    # 13 % of 1 kHz states lost, stamps jittered by up to 0.3 ms: every method within 0.5 %
    rng = np.random.default_rng(1)
    times = np.arange(12000) * 1e-3 + rng.uniform(-3e-4, 3e-4, 12000)
    values = math.radians(7.0) * np.sin(2 * math.pi * 1.6 * times)
    keep = lost_states(times.size)
    assert 0.12 <= 1.0 - keep.size / times.size <= 0.14
    found = frequencies(track(make_tracker(method), times, values, keep), start=8.0)
    assert np.all(np.abs(found / 1.6 - 1.0) <= 0.005), method


@pytest.mark.parametrize('f1, f2', [(2.0, 1.4), (1.6, 2.0), (1.4, 2.5)])
def test_a_blended_frequency_step_is_reported_old_then_new_never_in_between(f1, f2):
    times, values = reference([(0.0, multisine([(7, f1)])),
                               (8.0, multisine([(7, f2)], start=8.0))], 11.0)
    estimates = track(make_tracker('multires'), times, values)
    found = frequencies(estimates, start=3.0)
    assert np.all(np.isfinite(found))
    old = np.abs(found / f1 - 1.0) <= 0.002
    new = np.abs(found / f2 - 1.0) <= 0.005
    assert np.all(old | new)
    switch = int(np.argmax(new))
    assert np.all(old[:switch]) and np.all(new[switch:])          # switches once
    switched_at = [t for t, e in estimates if t >= 3.0][switch]
    assert switched_at <= 8.0 + 1.0                              # by the blend's end
    # before switching it announces the coming tone and when it takes over (mid-blend)
    coming = [e for t, e in estimates if e.next_tone is not None]
    assert coming and abs(coming[0].next_tone.frequency / f2 - 1.0) <= 0.005
    assert coming[0].next_time == pytest.approx(8.5, abs=0.02)


@pytest.mark.parametrize('second', [(5, 0.8), (5, 2.4), (10, 0.8), (10, 2.4)])
def test_figure_7_dual_sines_keep_the_stronger_or_held_tone(second):
    times, values = reference([(0.0, multisine([(10, 1.6)])),
                               (6.0, multisine([(10, 1.6), second], start=6.0))], 12.0)
    found = frequencies(track(make_tracker('multires'), times, values), start=3.0)
    assert np.all(np.abs(found / 1.6 - 1.0) <= 1e-3)


def test_figure_10_dual_sine_from_rest_and_added_picks_1_6_hz():
    times, values = reference([(0.5, multisine([(10, 1.6), (5, 2.4)])),
                               (6.0, multisine([(5, 1.6), (2.5, 0.8)], start=6.0))], 12.0)
    estimates = track(make_tracker('multires'), times, values)
    found = frequencies(estimates, start=3.5)
    assert np.all(np.abs(found / 1.6 - 1.0) <= 1e-3)
    tones = sorted(tone.frequency for tone in estimates[-1][1].tones)
    assert tones == pytest.approx([0.8, 1.6], abs=1e-4)


def test_a_chirp_is_followed_at_the_window_end_not_half_a_window_late():
    rate, beta = 1000.0, 0.04
    times = np.arange(int(12 * rate)) / rate
    values = math.radians(7) * np.sin(2 * math.pi * (1.3 * times + 0.5 * beta * times ** 2))
    estimates = track(make_tracker('multires'), times, values)
    late = [(t, e.tone.frequency) for t, e in estimates if t > 4.0]
    errors = [f / (1.3 + beta * t) - 1.0 for t, f in late]
    assert np.max(np.abs(errors)) <= 1e-3                        # half a window: 1.5 %


@pytest.mark.parametrize('snr_db', [20.0, 40.0])
def test_frequency_error_at_the_bound_of_its_two_period_window(snr_db):
    rate, amplitude, trials = 200.0, 0.1745, 60
    sigma = amplitude / math.sqrt(2.0 * 10 ** (snr_db / 10.0))
    rng = np.random.default_rng(int(snr_db))
    times = np.arange(600) / rate
    errors = []
    for _ in range(trials):
        x = amplitude * np.sin(2 * math.pi * 1.6 * times + rng.uniform(-3, 3)) + rng.normal(
            0.0, sigma, times.size)
        errors.append(track(make_tracker('multires'), times, x)[-1][1].tone.frequency - 1.6)
    ratio = math.sqrt(np.mean(np.square(errors)) / frequency_crb(amplitude, sigma, 250, rate))
    assert ratio <= 1.35                       # 1.07 over 2000 trials (bench)


def test_not_enough_data_is_reported_once_per_change_of_status():
    times, values = reference([(0.0, multisine([(7, 1.6)]))], 5.0)
    estimates = [e for _, e in track(make_tracker('multires'), times, values)]
    codes = [e.code for e in estimates]
    changes = [e.code for e in estimates if e.changed]
    assert codes[0] == 'not_enough_data' and 'not enough data' in estimates[0].status
    assert changes == [codes[0]] + [b for a, b in zip(codes, codes[1:]) if a != b]
    assert codes[-1] == 'ok' and estimates[-1].tone.frequency == pytest.approx(1.6, abs=1e-6)


def test_a_window_that_stands_still_is_no_motion_not_an_error():
    # found by the ROS fuzz test: a reference that holds still over the fit window (after
    # moving) divided by its zero variance
    from vts_control.core.tone_trackers import make_tracker
    tracker = make_tracker('multires')
    estimates = []
    for k in range(3000):
        t = k / 200.0
        q = 0.1 * math.sin(2 * math.pi * 1.6 * t) if k < 1200 else 0.05
        estimate = tracker.step(t, q)
        if estimate is not None:
            estimates.append(estimate)
    assert estimates[-1].tone is None and estimates[-1].code == 'no_motion'


def test_a_sweep_past_the_band_is_reported_at_the_band_edge_not_beyond_it():
    # the chirp term extrapolates the frequency to the window's end: 3.06 Hz was reported
    # for a band ending at 3 Hz (at the default band's 20 Hz the stiffness controller refuses it)
    t = np.arange(0.0, 12.0, 0.001)
    x = 0.1 * np.sin(2.0 * math.pi * (2.0 * t + 0.5 * (2.0 / 12.0) * t ** 2))   # 2 -> 4 Hz
    found = frequencies(track(make_tracker('multires', TrackerSettings(max_frequency=3.0)),
                              t, x))
    assert np.nanmax(found) <= 3.0 and np.count_nonzero(found == 3.0) > 0
