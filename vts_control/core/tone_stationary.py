"""
The stationary part of the multi-resolution tracker: a short joint fit, a long window.

Noise does not need a 4 s window: the Cramer-Rao bound for one period at 200 Hz and 20 dB
is about 8 mHz. What a short window cannot do is *find* close tones (its spectrum does not
separate them), and what a long one cannot do is follow a change. So, at each update:

1. candidates: the previous tones (warm start) and the peaks of the Hann spectrum of the
   long window (``long_window``, 4 s: it separates tones 0.3 Hz apart);
2. the joint least-squares fit (:mod:`vts_control.core.tone_fit`) on the newest
   ``periods`` periods of the dominant tone (2 by default, at least ``min_window``),
   lengthened to ``resolution / spacing`` where two fitted tones are close (the fit is
   ill-conditioned below about half a beat period);
3. tones below ``prune`` of the strongest amplitude (or within 5 standard deviations of the
   residual) and duplicates are dropped, a tone the candidates missed is searched in the
   residual, and the rest refitted; the dominant tone carries a linear chirp term, so a
   drifting frequency is reported at the window's end instead of lagging half a window;
4. the dominant tone is the one with the most power A^2 / 2 (as the paper selects it),
   kept until another has ``1 + hysteresis`` times its power.
"""

import math

import numpy as np

from vts_control.core.tone_estimation import NO_MOTION, OK, Tone, ToneEstimate
from vts_control.core.tone_fit import fit_tones, SIGNIFICANCE, spectral_peaks, strongest_peak
from vts_control.core.tone_tracking import StampedTracker, TrackerSettings

#: |chirp| above this many of its standard deviations: report the frequency at the end.
CHIRP_SIGNIFICANCE = 5.0


class StationaryTracker(StampedTracker):
    """The stationary fit of the module docstring (the blends are the subclass's)."""

    def __init__(self, settings=TrackerSettings()):
        """Start without tones."""
        super().__init__(settings)
        self.tones = []            # fitted frequencies (Hz) of the last estimate, dominant first
        self.dominant = None       # frequency (Hz) of the last dominant tone
        self.updates = 0

    def candidates(self, values):
        """
        Warm-start frequencies first, then the long window's spectral peaks not yet held.

        With warm-start tones the spectrum is looked at every fourth update only (a new
        tone also shows in the fit's residual, which is searched at every update).
        """
        s = self.settings
        out = list(self.tones)
        self.updates += 1
        if out and self.updates % 4:
            return out
        merge = 0.5 / s.long_window
        for peak in spectral_peaks(values, s.rate, s.band, int(s.max_tones)):
            if all(abs(peak - f) > merge for f in out):
                out.append(float(peak))
        return out[:int(s.max_tones)]

    def window_for(self, frequencies):
        """Fit window (s): ``periods`` of the first tone, ``resolution`` / closest spacing."""
        s = self.settings
        window = s.periods / frequencies[0]
        if len(frequencies) > 1:
            spacing = np.min(np.diff(np.sort(frequencies)))
            window = max(window, s.resolution / max(spacing, 1e-6))
        return min(max(window, s.min_window), s.long_window)

    def fit(self, times, values, frequencies):
        """
        Fit on the newest window for ``frequencies``; drop weak and duplicate tones, refit.

        Return (fit, centred times, window values, index of the dominant tone).
        """
        s = self.settings
        searched = False
        for _ in range(5):
            window = self.window_for(frequencies)
            n = min(values.size, s.samples(window))
            t, x = times[-n:] - 0.5 * (times[-n] + times[-1]), values[-n:]
            result = fit_tones(t, x, frequencies, s.band, chirp=True, tolerance=1e-6,
                               max_step=0.25 / window)
            amplitudes = result.amplitudes
            # a tone counts if it is not lost beside the strongest and stands out of the
            # residual (5 standard deviations of a least-squares amplitude)
            noise = SIGNIFICANCE * float(np.std(result.residual)) * math.sqrt(2.0 / n)
            floor = min(max(s.prune * np.max(amplitudes), noise), np.max(amplitudes))
            kept = []
            for i in np.argsort(amplitudes)[::-1]:
                if amplitudes[i] >= floor and all(
                        abs(result.frequencies[i] - result.frequencies[j]) > 0.25 / window
                        for j in kept):
                    kept.append(int(i))
            first = self.choose(result, kept, window)
            kept = [first] + [i for i in kept if i != first]
            refit = [float(result.frequencies[i]) for i in kept]
            if not searched and len(refit) < s.max_tones:
                # a tone the candidates missed (a new command's, still weak) is in the residual
                searched = True
                peak, amplitude = strongest_peak(result.residual, s.rate, s.band)
                if amplitude > max(floor, SIGNIFICANCE * float(np.std(result.residual))
                                   * math.sqrt(3.0 / n)) and all(
                        abs(peak - f) > 0.5 / window for f in refit):
                    frequencies = refit + [peak]
                    continue
            if kept == list(range(len(frequencies))) and abs(
                    self.window_for(refit) - window) <= 0.1 * window:
                break
            frequencies = refit
        return result, t, x, first

    def choose(self, result, indices, window):
        """Index of the dominant tone among ``indices``, with hysteresis on the last choice."""
        amplitudes = result.amplitudes
        best = max(indices, key=lambda i: amplitudes[i])
        if self.dominant is None:
            return best
        tolerance = max(0.25 / window, 0.02 * self.dominant)
        kept = min(indices, key=lambda i: abs(result.frequencies[i] - self.dominant))
        if abs(result.frequencies[kept] - self.dominant) <= tolerance and (
                amplitudes[best] ** 2 <= (1.0 + self.settings.hysteresis)
                * amplitudes[kept] ** 2):
            return kept
        return best

    def report(self, result, t, x, first):
        """Turn the fit into the estimate at the window's end (tone ``first`` dominant)."""
        end = float(t[-1])
        variance = float(np.var(x))
        if not variance > 1e-14:             # the fit window stands still
            return ToneEstimate(None, 0.0, 'no motion in the fit window', NO_MOTION)
        tones = []
        for k, (f, a, b) in enumerate(zip(result.frequencies, result.cosine, result.sine)):
            chirp = result.chirp if k == 0 else 0.0
            theta = 2.0 * math.pi * (f * end + 0.5 * chirp * end ** 2)
            if chirp and abs(chirp) > CHIRP_SIGNIFICANCE * result.chirp_sigma:
                low, high = self.settings.band        # the sweep's end, within the band
                f = min(max(f + chirp * end, low), high)
            amplitude = math.hypot(a, b)
            tones.append(Tone(float(f), amplitude,
                              math.remainder(math.atan2(a, b) + theta, 2.0 * math.pi),
                              min(1.0, 0.5 * amplitude ** 2 / variance)))
        residual = float(np.mean((result.residual - result.residual.mean()) ** 2))
        dominant = tones[first]
        sigma = result.frequency_sigma[first]
        if first == 0 and dominant.frequency != result.frequencies[0]:
            sigma = math.sqrt(max(0.0, sigma ** 2 + end ** 2 * result.chirp_sigma ** 2
                                  + 2.0 * end * result.chirp_covariance))
        self.dominant = dominant.frequency
        return ToneEstimate(dominant, max(0.0, 1.0 - residual / variance), 'ok', OK,
                            frequency_sigma=float(sigma), tones=tuple(tones))
