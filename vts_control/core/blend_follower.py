"""
Following a command's blend without preview: hold the old tone, then switch once.

The multi-resolution tracker predicts each new sample from its last stationary fit; when the
prediction error exceeds ``detection`` times the dominant amplitude (and five times the
fit's own residual), a transition has begun. From then on a :class:`BlendFollower` fits the
blend model (:func:`vts_control.core.tone_blend.fit_blend`) to the data from just before the
transition to now, and tells the tracker what to report:

- the *old* dominant tone (held, at its pre-blend frequency) while the old motion carries
  more power at the newest sample, ``((1 - s) A_old)^2`` against ``(s A_new)^2``;
- the new motion's dominant tone once it carries ``1 + hysteresis`` times more and its
  frequency agrees within 0.05 % over three updates (a settled fit, not a local minimum);
- done, once the blend is over and the data after it fills the stationary fit window; or
  abandoned, when the data is not a blend (half a ramp after the detection the model
  still leaves more than 1e-6 of the amplitude, or twice the noise, at three updates in a
  row: a sweep starting, a sampled trajectory; measured 1e-6 to 1e-4 for a sweep's onset,
  below 1e-10 for a blend), and the stationary fit takes over.

So the reported frequency is the old tone's or the new tone's, never one in between, and it
changes once.
"""

import math

import numpy as np

from vts_control.core.blend_search import blend_rms, blend_search
from vts_control.core.tone_blend import blend_shape, fit_blend, takeover_fraction

#: The new tone's frequency must repeat within this share at three consecutive updates.
STABLE = 5e-4
#: A blend fit explaining less than this share of the RMS is not a blend.
MISFIT = 1e-2
#: Not a blend after this share of the blend ramp with three misfits in a row.
ABANDON = 0.5
#: A fit leaving less than this share of the amplitude is exact: no more fresh searches.
EXACT = 1e-6


class BlendFollower:
    """The state of one blend being followed (see the module docstring)."""

    def __init__(self, settings, held, dominant_amplitude, detected, noise=0.0):
        """
        Start following a blend detected at ``detected`` (s).

        ``held``: the old tones' frequencies (Hz), dominant first (none: from rest);
        ``dominant_amplitude``: its amplitude (rad); ``noise``: the residual RMS (rad) of
        the stationary fit before the blend (a blend fit leaving no more than twice that
        is exact).
        """
        self.settings = settings
        self.held = [float(f) for f in held]
        self.amplitude = float(dominant_amplitude)
        self.noise = float(noise)
        self.detected = float(detected)
        self.origin = detected - 0.5 * settings.blend_ramp - (
            1.0 / self.held[0] if self.held else 0.0)
        self.fit = None
        self.fits = {}
        self.previous = None
        self.agreed = 0
        self.updates = 0
        self.misfits = 0
        self.racing = (False, True)
        self.coming = None          # (tone index, takeover time s) once the fit has settled
        self.wins = {}
        self.switched = False

    def fresh(self, t, x, continued, scale):
        """
        Fit from new tones found one by one by the exact search.

        The first tone from the best of a few blend starts before the detection, then more
        tones while the fit is not exact (a dual sine started from rest has two).
        """
        s = self.settings
        best = None
        for lead in (0.05, 0.12):
            start = self.detected - lead * s.blend_ramp
            if np.count_nonzero(t >= start) < 8:
                continue
            frequency, _ = blend_search(t, x, self.held, start, s.blend_ramp, continued, s.band)
            if not math.isfinite(frequency):
                continue
            rest = blend_rms(t, x, self.held, [frequency], start, s.blend_ramp, continued)
            if best is None or rest < best[0]:
                best = (rest, start, frequency)
        if best is None:
            return None
        _, start, frequency = best
        fit = fit_blend(t, x, self.held, [frequency], start, s.blend_ramp,
                        (s.min_ramp, s.max_ramp), s.band, continued)
        while fit.rms > EXACT * scale and fit.frequencies.size < self.settings.max_tones:
            new = list(fit.frequencies[fit.held:])
            frequency, _ = blend_search(t, x, self.held, fit.start, fit.ramp, continued, s.band,
                                        new)
            if not math.isfinite(frequency):
                break
            more = fit_blend(t, x, self.held, new + [frequency], fit.start, fit.ramp,
                             (s.min_ramp, s.max_ramp), s.band, continued)
            if more.rms > 0.5 * fit.rms or not self.distinct(more, t):
                break
            fit = more
        return fit

    @staticmethod
    def resolution(t, start):
        """Tones closer than a quarter cycle over the new motion's data are one tone (Hz)."""
        return 0.25 / max(float(t[-1]) - start, 1e-3)

    def refit(self, t, x, continued, scale):
        """Warm start from the last fit of this variant; a fresh search until one is exact."""
        s = self.settings
        last = self.fits.get(continued)
        found = []
        if last is not None:
            found.append(fit_blend(t, x, self.held, last.frequencies[last.held:], last.start,
                                   last.ramp, (s.min_ramp, s.max_ramp), s.band, continued,
                                   iterations=4))
        if last is None or (found[0].rms > EXACT * scale and self.updates % 2 == 0):
            found.append(self.fresh(t, x, continued, scale))
        # an amplitude far above the signal's is an ill-conditioned fit, not a tone; a new
        # tone on a held one is the other variant's explanation
        found = [f for f in found if f is not None and np.max(f.new) <= 2.0 * scale
                 and self.distinct(f, t)]
        self.fits[continued] = best = min(found, key=lambda f: f.rms) if found else None
        return best

    def variants(self, t, x):
        """Fit both variants, held tones stopping or going on, until one has won twice."""
        scale = max(self.amplitude, float(np.max(np.abs(x - np.mean(x)))))
        fits = [self.refit(t, x, continued, scale) for continued in self.racing]
        fits = [f for f in fits if f is not None]
        if not fits:
            return None
        stops = [f for f in fits if not f.continued]
        goes_on = [f for f in fits if f.continued]
        # the held tones going on is the simpler explanation only if it fits clearly better
        if stops and (not goes_on or stops[0].rms <= 2.0 * goes_on[0].rms):
            best = stops[0]
        else:
            best = goes_on[0]
        if len(self.racing) > 1 and len(fits) == 2:
            # decided only when one variant is exact and the other clearly is not: early
            # on both fit the little data there is
            winner, loser = sorted(fits, key=lambda f: f.rms)
            clear = winner.rms <= EXACT * scale and loser.rms > 100.0 * winner.rms
            self.wins[winner.continued] = self.wins.get(winner.continued, 0) + 1 if clear else 0
            self.wins[loser.continued] = 0
            if self.wins[winner.continued] >= 2:
                self.racing = (winner.continued,)
        return best

    def update(self, times, values):
        """
        Refit with the data since ``origin``; return (what, tone index or None).

        ``what`` is ``'old'`` (report the held dominant tone), ``'new'`` (report tone
        ``index`` of :attr:`fit`), ``'done'`` or ``'abandon'``.
        """
        s = self.settings
        keep = np.nonzero(times >= max(self.origin, times[-1] - s.long_window))[0]
        # every second grid sample (100 Hz at the default rate) is plenty for the fit; the
        # newest sample is always in
        keep = keep[(keep[-1] - keep) % 2 == 0]
        t, x = times[keep], values[keep]
        now = float(t[-1])
        self.updates += 1
        fit = self.variants(t, x)
        if fit is None:
            return 'old', None
        self.fit = fit
        scale = max(self.amplitude, float(np.max(np.abs(x - np.mean(x)))))
        # the blend model is exact for the link controller's blends (to 1e-10 of the
        # amplitude); a sweep or a sampled trajectory leaves 1e-6 to 1e-4
        misfit = fit.rms > max(EXACT * scale, 2.0 * self.noise)
        self.misfits = self.misfits + 1 if misfit else 0
        if self.misfits >= 3 and now - self.detected > ABANDON * s.blend_ramp:
            return 'abandon', None
        if now - self.detected > 2.0 * s.max_ramp + s.long_window:
            return 'abandon', None
        index = self.new_dominant(fit, scale)
        frequency = float(fit.frequencies[index]) if index is not None else 0.0
        agrees = self.previous is not None and abs(frequency - self.previous) <= STABLE * max(
            frequency, 1e-9)
        self.agreed = self.agreed + 1 if agrees else 0
        self.previous = frequency
        end = fit.start + fit.ramp
        periods = s.periods / frequency if index is not None else s.min_window
        if now >= end + periods:
            return 'done', index
        if index == 0 and self.held:         # the old dominant tone goes on as the new one
            return 'old', None
        weight = float(blend_shape(now, fit.start, fit.ramp))
        old_power = ((1.0 - weight) * fit.old[0]) ** 2 if self.held else 0.0
        settled = index is not None and self.agreed >= 2 and fit.rms <= MISFIT * scale
        if settled and self.held:
            # the coming tone and when it takes over: a preview from the data
            self.coming = (index, fit.start + fit.ramp * takeover_fraction(
                float(fit.old[0]), float(fit.new[index])))
        if index is not None and (self.switched or (
                settled and (weight * fit.new[index]) ** 2 > (1.0 + s.hysteresis) * old_power)):
            self.switched = True
            return 'new', index
        return 'old', None

    def distinct(self, fit, t):
        """
        Tell whether the new tones of ``fit`` stand apart.

        From each other (and, where the held tones go on, from those) by
        :meth:`resolution`; where they stop, a new tone within 1 % of a held one would be
        the held tone going on (the other variant).
        """
        apart = self.resolution(t, fit.start)
        frequencies = fit.frequencies
        for i in range(fit.held, frequencies.size):
            others = np.delete(frequencies, i)
            near = np.abs(others - frequencies[i])
            held = np.arange(others.size) < fit.held
            limit = np.where(held & (not fit.continued), 0.01 * frequencies[i], apart)
            if np.any(near < limit):
                return False
        return True

    def new_dominant(self, fit, scale):
        """
        Index of the new motion's dominant tone, None if it has none (a stop).

        The held dominant tone (index 0), where it goes on, is kept unless another carries
        ``1 + hysteresis`` times its power; tones below ``prune`` of ``scale`` do not count.
        """
        new = fit.new
        index = int(np.argmax(new))
        if new[index] < self.settings.prune * scale:
            return None
        if self.held and index != 0 and new[index] ** 2 <= (
                1.0 + self.settings.hysteresis) * new[0] ** 2:
            return 0
        return index
