"""
The multi-resolution tone tracker: the stationary fit, and a command's blend followed.

Between commands the stationary fit of :mod:`vts_control.core.tone_stationary` (two
periods, candidates from a 4 s window) reports the dominant tone. Each new sample is also
compared with that fit's prediction: when the prediction fails, a command's blend has begun
and a :class:`~vts_control.core.blend_follower.BlendFollower` fits the link controller's
blend model (old tones fading, new ones growing with the C4 smooth step), so the estimate
is the old tone or the new one, never a frequency in between, changes once, and announces
the coming tone with the time it takes over (``next_tone``, ``next_time``). From rest, any
motion starts such a blend from rest.
"""

import math

import numpy as np

from vts_control.core.blend_follower import BlendFollower
from vts_control.core.tone_estimation import BLEND, NO_MOTION, NO_PEAK, Tone, ToneEstimate
from vts_control.core.tone_fit import fit_tones, predict, unsteady
from vts_control.core.tone_stationary import StationaryTracker
from vts_control.core.tone_tracking import TrackerSettings
#: At rest, a change of the position by this much (rad) starts a blend from rest.
REST = 1e-6


class MultiResolutionTracker(StationaryTracker):
    """Dominant tone by a short joint fit with candidates from a long window, and blends."""

    def __init__(self, settings=TrackerSettings()):
        """Start without tones."""
        super().__init__(settings)
        self.model = None          # (fit, centre time s, dominant index) for predictions
        self.checked = -math.inf   # newest grid time already compared with a prediction
        self.since = -math.inf     # the stationary fit uses no data before (after a blend)
        self.follower = None       # a BlendFollower while a blend is followed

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
