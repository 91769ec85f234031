"""
Dominant-tone estimation of the desired link trajectory q_l,d (the paper's Figure 5).

A sliding window of N samples at rate fs. The strongest peaks of the zero-padded Hann
spectrum give initial frequencies; then all tones are fitted jointly by Gauss-Newton least
squares, ``x(t) = c + sum_k a_k cos(2 pi f_k t) + b_k sin(2 pi f_k t)`` (the maximum-likelihood
estimate for tones in white noise, which also removes the leakage bias between close tones).
The tone with the most power A^2 / 2 is dominant (as the paper selects it), with hysteresis:
the previous choice is kept until another tone carries ``1 + hysteresis`` times its power.
``power_share`` is the tone's power over the window's variance; the confidence is the share of
the variance the fit explains.

This is the fixed 4 s window of the first release (``method: window``); it counts samples as
equally spaced. The stamped trackers (:mod:`vts_control.core.tone_tracking`) resample stamped
input first and include the fast multi-resolution fit. The fit itself is shared:
:mod:`vts_control.core.tone_fit`.
"""

from dataclasses import dataclass
import math
from typing import Optional, Tuple

import numpy as np

from vts_control.core.tone_fit import fit_tones, spectral_peaks

#: Status codes of :class:`ToneEstimate` (the text in ``status`` carries the numbers).
OK, NOT_ENOUGH_DATA, NON_FINITE, NO_MOTION, NO_PEAK, BLEND = (
    'ok', 'not_enough_data', 'non_finite', 'no_motion', 'no_peak', 'blend')


@dataclass(frozen=True)
class Tone:
    """An estimated tone: frequency (Hz), amplitude (rad), phase (rad) at the window's end."""

    frequency: float
    amplitude: float
    phase: float
    power_share: float

    @property
    def omega(self):
        """Angular frequency in rad/s."""
        return 2.0 * math.pi * self.frequency


@dataclass(frozen=True)
class ToneEstimate:
    """
    The dominant tone (or None: not enough data / no tone) and a quality in [0, 1].

    ``status`` is the text (with the numbers), ``code`` one of the status codes above;
    ``changed`` is true on the first estimate with a new code (log on change).
    ``frequency_sigma`` is the standard deviation of the frequency (Hz), ``time`` the stamp
    (s) the estimate refers to, ``tones`` every tone found. Inside a blend, ``next_tone`` is
    the coming motion's dominant tone and ``next_time`` (s) when it takes over.
    """

    tone: Optional[Tone]
    confidence: float
    status: str
    code: str = OK
    changed: bool = False
    frequency_sigma: float = math.nan
    time: float = math.nan
    tones: Tuple[Tone, ...] = ()
    next_tone: Optional[Tone] = None
    next_time: float = math.nan


class ToneEstimator:
    """Dominant tone of the last ``window`` samples at ``rate`` Hz."""

    def __init__(self, rate, window, min_frequency=0.2, max_frequency=20.0, hysteresis=0.2,
                 max_peaks=4, padding=4):
        """Prepare the window function and the frequency search band."""
        self.rate, self.window = float(rate), int(window)
        self.min_frequency, self.max_frequency = min_frequency, max_frequency
        self.hysteresis, self.max_peaks, self.padding = hysteresis, max_peaks, padding
        self.taper = np.hanning(self.window)
        self.taper_sum = float(np.sum(self.taper))
        self.times = np.arange(self.window) / self.rate
        self.previous = None

    def fit(self, signal, frequencies, iterations=8):
        """Jointly fit tones at the given initial frequencies; return (freqs, a, b, resid)."""
        result = fit_tones(self.times, signal, frequencies,
                           (self.min_frequency, self.max_frequency), iterations=iterations)
        return result.frequencies, result.cosine, result.sine, result.residual

    def _tone(self, frequency, a, b, variance):
        # a cos + b sin = A sin(w t + phi): A = hypot(a, b), phi = atan2(a, b); phase at the
        # window's last sample
        amplitude = math.hypot(a, b)
        phase = math.remainder(math.atan2(a, b) + 2.0 * math.pi * frequency * self.times[-1],
                               2.0 * math.pi)
        share = min(1.0, 0.5 * amplitude ** 2 / variance) if variance > 0 else 0.0
        return Tone(float(frequency), amplitude, phase, share)

    def estimate(self, samples):
        """Estimate the dominant tone of the last ``window`` samples (an array-like)."""
        samples = np.asarray(samples, dtype=float)
        if samples.size < self.window:
            return ToneEstimate(None, 0.0, f'not enough data: {samples.size} of {self.window} '
                                f'samples', NOT_ENOUGH_DATA)
        signal = samples[-self.window:]
        if not np.all(np.isfinite(signal)):
            return ToneEstimate(None, 0.0, 'the window holds NaN or inf samples', NON_FINITE)
        signal = signal - np.mean(signal)
        variance = float(np.mean(signal ** 2))
        if variance < 1e-14:
            return ToneEstimate(None, 0.0, 'no motion in the window', NO_MOTION)
        peaks = spectral_peaks(signal, self.rate, (self.min_frequency, self.max_frequency),
                               self.max_peaks, self.padding, taper=self.taper)
        if peaks.size == 0:
            return ToneEstimate(None, 0.0, 'no spectral peak in the band', NO_PEAK)
        resolution = self.rate / self.window
        frequencies, a, b, residual = self.fit(signal, peaks)
        tones = [self._tone(f, ak, bk, variance) for f, ak, bk in zip(frequencies, a, b)]
        explained = max(0.0, 1.0 - float(np.mean(residual ** 2)) / variance)
        best = max(tones, key=lambda tone: tone.amplitude)
        if self.previous is not None:
            kept = min(tones, key=lambda tone: abs(tone.frequency - self.previous))
            if abs(kept.frequency - self.previous) <= resolution and (
                    best.amplitude ** 2 <= (1.0 + self.hysteresis) * kept.amplitude ** 2):
                best = kept
        self.previous = best.frequency
        return ToneEstimate(best, explained, 'ok', tones=tuple(tones))
