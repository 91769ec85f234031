"""Adaptive feed-forward of the dominant tones: bounded, frozen on changes, and what it buys."""

from dataclasses import replace
import math

from closed_loop import controller_for, run, Scenario
import pytest
from vts_control.core.gains import LinkControlGains
from vts_control.core.harmonic_feedforward import HarmonicFeedForward, tone_response
from vts_control.core.loop_design import state_feedback
from vts_control.core.parameters import ModelParameters

MODEL, GAINS = ModelParameters(), LinkControlGains()
FEEDBACK = state_feedback(MODEL, 70.8, GAINS)


def adapted(frequencies, seconds, error, now=0.0, tones=None):
    tones = tones or HarmonicFeedForward(MODEL, GAINS)
    tones.set_frequencies(frequencies, now)
    tones.schedule(70.8, FEEDBACK)
    for k in range(int(seconds * 1000)):
        tones.step(1e-3, now + k * 1e-3, error(now + k * 1e-3), True)
    return tones


def test_the_adaptation_cancels_a_missing_link_torque_through_the_model_response():
    # a missing 0.5 N*m at 1.6 Hz gives the error G (W - C); C must converge to W
    g = tone_response(MODEL, 70.8, FEEDBACK, 1.6)
    tones = HarmonicFeedForward(MODEL, GAINS)
    tones.set_frequencies([1.6], 0.0)
    tones.schedule(70.8, FEEDBACK)
    for k in range(6000):
        tone = tones.tones[0]
        error = ((0.5 - tone.amplitude) * g * complex(math.cos(tone.phase),
                                                      math.sin(tone.phase))).real
        tones.step(1e-3, k * 1e-3, error, True)
    assert tones.tones[0].amplitude == pytest.approx(0.5, abs=0.01)


def test_amplitudes_are_bounded():
    tones = adapted([1.6], 5.0, lambda t: 0.5 * math.sin(2 * math.pi * 1.6 * t) + 0.5)
    assert all(abs(t.amplitude) <= GAINS.harmonic_limit + 1e-12 for t in tones.tones)
    assert abs(tones.offset.amplitude) <= GAINS.harmonic_limit + 1e-12


def test_a_changed_frequency_freezes_the_adaptation_and_keeps_the_phase_continuous():
    def error(t):
        return 1e-3 * math.sin(2 * math.pi * 1.6 * t)

    tones = adapted([1.6], 2.0, error)
    before = tones.tones[0].amplitude
    correction = tones.correction()
    tones.set_frequencies([1.62], 2.0)               # 1.25 %: the same tone, retuned
    assert tones.tones[0].amplitude == before and tones.correction()[0] == correction[0]
    adapted([1.62], GAINS.harmonic_freeze * 0.9, error, now=2.0, tones=tones)
    assert tones.tones[0].amplitude == before         # frozen
    tones.set_frequencies([3.0], 3.0)                # a new tone; the old one fades out
    assert [t.frequency for t in tones.tones] == [3.0, 1.62] and tones.tones[1].fading
    adapted([3.0], 5.0, lambda t: 0.0, now=3.0, tones=tones)
    assert [t.frequency for t in tones.tones] == [3.0]
    tones.reset(8.0)
    assert tones.correction() == (0.0, 0.0, 0.0)


def test_exact_tracking_with_low_gains_under_model_error():
    # plant I_l, m_l and friction 10 % above the model, at the plant's antiresonance
    scenario = Scenario(stiffness=70.8 * 1.1, mismatch=0.1, seconds=10.0, settle=7.0)
    pd_only = run(scenario, controller_for(replace(GAINS, harmonic_rate=0.0)))
    adaptive = run(scenario, controller_for(GAINS))
    assert adaptive.tracking <= 0.01 < pd_only.tracking
