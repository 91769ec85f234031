"""
The multi-resolution tone tracker: a short fit window, a long window to find the tones.

Noise does not need a 4 s window: the Cramer-Rao bound for one period at 200 Hz and 20 dB
is about 8 mHz. What a short window cannot do is *find* close tones (its spectrum does not
separate them), and what a long one cannot do is follow a change. So, at each update:

1. candidates: the previous tones (warm start) and the peaks of the Hann spectrum of the
   long window (``long_window``, 4 s: it separates tones 0.3 Hz apart);
2. the joint least-squares fit (:mod:`vts_control.core.tone_fit`) on the newest
   ``periods`` periods of the dominant tone (2 by default, at least ``min_window``),
   lengthened to ``resolution / spacing`` where two fitted tones are close (the fit is
   ill-conditioned below about one beat period);
3. tones below ``prune`` of the strongest amplitude and duplicates are dropped and the rest
   refitted; the dominant tone carries a linear chirp term, so a drifting frequency is
   reported at the window's end instead of lagging half a window;
4. the dominant tone is the one with the most power A^2 / 2 (as the paper selects it),
   kept until another has ``1 + hysteresis`` times its power.

During a command's blend the old tone fades and the new one grows inside the window: both
are fitted, each at its own frequency, so the estimate is the old tone or the new one, never
a frequency in between; it switches when the new tone has more power in the window.
"""

import math

import numpy as np

from vts_control.core.blend_follower import BlendFollower
from vts_control.core.tone_estimation import BLEND, NO_MOTION, NO_PEAK, OK, Tone, ToneEstimate
from vts_control.core.tone_fit import (
    fit_tones, predict, SIGNIFICANCE, spectral_peaks, strongest_peak, unsteady)
from vts_control.core.tone_tracking import StampedTracker, TrackerSettings

#: |chirp| above this many of its standard deviations: report the frequency at the end.
CHIRP_SIGNIFICANCE = 5.0
#: At rest, a change of the position by this much (rad) starts a blend from rest.
REST = 1e-6


class MultiResolutionTracker(StampedTracker):
    """Dominant tone by a short joint fit with candidates from a long window."""

    def __init__(self, settings=TrackerSettings()):
        """Start without tones."""
        super().__init__(settings)
        self.tones = []            # fitted frequencies (Hz) of the last estimate, dominant first
        self.dominant = None       # frequency (Hz) of the last dominant tone
        self.model = None          # (fit, centre time s, dominant index) for predictions
        self.checked = -math.inf   # newest grid time already compared with a prediction
        self.since = -math.inf     # the stationary fit uses no data before (after a blend)
        self.follower = None       # a BlendFollower while a blend is followed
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

    def compute(self):
        """Estimate from the data held (see the module docstring)."""
        s = self.settings
        have = self.resampler.size
        if have < s.samples(s.min_window):
            return self.not_enough_data(have / s.rate, s.min_window)
        times, values = self.resampler.window(have)
        if self.follower is None:
            self.detect(times, values)
        if self.follower is not None:
            estimate = self.follow(times, values)
            if estimate is not None:
                return estimate
        usable = times >= self.since - 1e-9
        times, values = times[usable], values[usable]
        if float(np.var(values)) < 1e-14:
            self.tones, self.dominant = [], None
            # at rest: the model is the position held, its first change starts a blend
            self.model, self.checked = (None, float(np.mean(values)), 0), float(times[-1])
            return ToneEstimate(None, 0.0, 'no motion in the window', NO_MOTION)
        frequencies = self.candidates(values)
        if not frequencies:
            self.model = None
            return ToneEstimate(None, 0.0, 'no spectral peak in the band', NO_PEAK)
        result, t, x, first = self.fit(times, values, frequencies)
        self.tones = [float(result.frequencies[first])] + [
            float(f) for i, f in enumerate(result.frequencies) if i != first]
        need = self.window_for(self.tones)
        if values.size < s.samples(need) - 1 or s.periods / self.tones[0] > s.long_window:
            # a tone whose periods do not fit the long window cannot be told from a drift
            self.model = None
            return self.not_enough_data(values.size / s.rate,
                                        max(need, s.periods / self.tones[0]))
        if unsteady(result, t, x, first, s.rate, s.band):
            self.model = None
            if self.dominant is None:
                return self.not_enough_data(values.size / s.rate, need)
            tone = Tone(self.dominant, float(result.amplitudes[first]), math.nan, math.nan)
            return ToneEstimate(tone, 0.0, f'the window is not stationary: holding '
                                f'{self.dominant:.3f} Hz', BLEND, tones=(tone,))
        self.model = (result, 0.5 * (times[-t.size] + times[-1]), first)
        self.checked = float(times[-1])
        return self.report(result, t, x, first)

    def detect(self, times, values):
        """Compare the samples since the last estimate with the model's prediction."""
        fresh = times > self.checked + 1e-9
        if self.model is None or not np.any(fresh):
            return
        self.checked = float(times[-1])
        result, centre, first = self.model
        if result is None:            # at rest: any motion starts a blend from rest
            error, limit = np.abs(values[fresh] - centre), REST
            held, amplitude, noise = [], 0.0, 0.0
        else:
            noise = float(np.std(result.residual))
            error = np.abs(values[fresh] - predict(result, times[fresh] - centre))
            amplitude = float(result.amplitudes[first])
            limit = max(self.settings.detection * amplitude,
                        5.0 * float(np.std(result.residual)))
            held = [float(result.frequencies[first])] + [
                float(f) for i, f in enumerate(result.frequencies) if i != first]
        if np.max(error) > limit:
            onset = float(times[fresh][int(np.argmax(error > limit))])
            if held:
                held = self.clean_tones(times, values, held, onset)
            self.follower = BlendFollower(self.settings, held, amplitude, onset, noise)

    def clean_tones(self, times, values, held, onset):
        """
        Refit the old tones on two periods that end well before the detected ``onset``.

        The last estimate's window already held the first ~0.2 s of the blend (its change
        is too small to see there, yet it moves the frequency by ~1e-5), and the blend fit
        takes the old frequencies as exact.
        """
        s = self.settings
        end = onset - 0.3 * s.blend_ramp
        keep = (times <= end) & (times > end - s.periods / held[0])
        if np.count_nonzero(keep) < s.samples(s.min_window):
            return held
        t = times[keep] - 0.5 * (times[keep][0] + times[keep][-1])
        result = fit_tones(t, values[keep], held, s.band, tolerance=1e-10)
        return [float(f) for f in result.frequencies]

    def follow(self, times, values):
        """Report while a blend is followed; None once the stationary fit takes over again."""
        follower = self.follower
        what, index = follower.update(times, values)
        fit = follower.fit
        if what in ('done', 'abandon'):
            self.follower, self.model = None, None
            self.since = fit.start + fit.ramp if what == 'done' else -math.inf
            self.tones = []
            if what == 'done' and index is not None:
                order = [index] + [i for i in np.argsort(fit.new)[::-1] if i != index]
                self.tones = [float(fit.frequencies[i]) for i in order
                              if fit.new[i] >= self.settings.prune * fit.new[index]]
                self.dominant = self.tones[0]
            return None
        if what == 'new':
            frequency, amplitude = float(fit.frequencies[index]), float(fit.new[index])
        elif follower.held:
            frequency, amplitude = follower.held[0], follower.amplitude
        else:
            return ToneEstimate(None, 0.0, 'following a blend from rest', BLEND)
        self.dominant = frequency
        text = (f'following a blend from {follower.held[0]:.3f} Hz' if follower.held
                else 'following a blend from rest') + (
            f' to {frequency:.3f} Hz' if what == 'new' else '')
        tone = Tone(frequency, amplitude, math.nan, math.nan)
        scale = max(follower.amplitude, amplitude, 1e-12)
        confidence = 1.0 - min(1.0, fit.rms / scale) if fit is not None else 0.0
        coming, when = None, math.nan
        if what == 'old' and follower.coming is not None:
            i, when = follower.coming
            coming = Tone(float(fit.frequencies[i]), float(fit.new[i]), math.nan, math.nan)
        return ToneEstimate(tone, confidence, text, BLEND, tones=(tone,), next_tone=coming,
                            next_time=float(when))

    def report(self, result, t, x, first):
        """Turn the fit into the estimate at the window's end (tone ``first`` dominant)."""
        end = float(t[-1])
        variance = float(np.var(x))
        tones = []
        for k, (f, a, b) in enumerate(zip(result.frequencies, result.cosine, result.sine)):
            chirp = result.chirp if k == 0 else 0.0
            theta = 2.0 * math.pi * (f * end + 0.5 * chirp * end ** 2)
            if chirp and abs(chirp) > CHIRP_SIGNIFICANCE * result.chirp_sigma:
                f = f + chirp * end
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
