"""The dominant-tone estimator: accuracy, multi-tone choice, hysteresis, bad windows."""

import math

import numpy as np
import pytest

from vts_control.core.tone_estimation import ToneEstimator

RATE, WINDOW = 200.0, 800      # the node's defaults: 1 kHz decimated by 5, 4 s


def signal(tones, n=WINDOW, rate=RATE, noise=0.0, seed=0):
    t = np.arange(n) / rate
    x = sum(a * np.sin(2 * math.pi * f * t + p) for a, f, p in tones)
    return x + np.random.default_rng(seed).normal(0.0, noise, n) if noise else x


def test_single_tone_frequency_amplitude_and_phase():
    estimate = ToneEstimator(RATE, WINDOW).estimate(signal([(0.1745, 1.6, 0.3)]))
    tone = estimate.tone
    assert tone.frequency == pytest.approx(1.6, abs=1e-6)
    assert tone.amplitude == pytest.approx(0.1745, rel=1e-4)
    end_phase = math.remainder(2 * math.pi * 1.6 * (WINDOW - 1) / RATE + 0.3, 2 * math.pi)
    assert tone.phase == pytest.approx(end_phase, abs=1e-4)
    assert estimate.confidence == pytest.approx(1.0, abs=1e-6)


def test_the_tone_with_the_most_power_is_dominant_in_a_dual_sine():
    # a 5 s window holds whole periods of all three tones, so the window's variance is
    # exactly (A1^2 + A2^2) / 2 and the strong tone's share is 1 / 1.25
    for strong, weak in ((1.6, 0.8), (0.8, 1.6), (1.6, 2.4)):
        tone = ToneEstimator(RATE, 1000).estimate(
            signal([(0.1745, strong, 0.0), (0.0873, weak, 1.0)], n=1000)).tone
        assert tone.frequency == pytest.approx(strong, abs=1e-4)
        assert tone.power_share == pytest.approx(0.8, abs=0.02)


def test_hysteresis_keeps_the_choice_between_similar_tones():
    estimator = ToneEstimator(RATE, WINDOW, hysteresis=0.2)
    first = estimator.estimate(signal([(0.10, 1.6, 0.0), (0.09, 0.8, 0.0)])).tone
    assert first.frequency == pytest.approx(1.6, abs=1e-3)
    # now 0.8 Hz carries 10 % more power: within the hysteresis, 1.6 Hz is kept
    kept = estimator.estimate(signal([(0.10, 1.6, 0.0), (0.1049, 0.8, 0.0)])).tone
    assert kept.frequency == pytest.approx(1.6, abs=1e-3)
    switched = estimator.estimate(signal([(0.10, 1.6, 0.0), (0.13, 0.8, 0.0)])).tone
    assert switched.frequency == pytest.approx(0.8, abs=1e-3)


def test_noise_and_bad_windows():
    noisy = ToneEstimator(RATE, WINDOW).estimate(signal([(0.1, 1.6, 0.0)], noise=0.01))
    assert noisy.tone.frequency == pytest.approx(1.6, abs=2e-3)
    estimator = ToneEstimator(RATE, WINDOW)
    assert 'not enough data' in estimator.estimate(np.zeros(10)).status
    assert estimator.estimate(np.zeros(WINDOW)).tone is None
    bad = signal([(0.1, 1.6, 0.0)])
    bad[5] = np.nan
    assert 'NaN' in estimator.estimate(bad).status
