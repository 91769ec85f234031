"""
Planned points: the motion a plan ends in, and when it takes over.

Used by :mod:`vts_control.core.preview`. The points are exact (the link controller's own
reference), so the tests of steadiness are far tighter than for a measured signal, and
the points are interpolated with a cubic spline (linear interpolation of 100 Hz points is
0.3 % off at 2.5 Hz). The plan's end: a joint fit of its last two periods; if the plan
begins in another motion (or the present tone differs), the blend model fitted between
them gives when the new one takes over. A plan that sweeps gives the tone at the centre of
each two-period window, every 0.1 s; one that sweeps into a held tone, those tones and then
the held one. A plan whose end is inside a change (a sweep fading into a stop) is read up
to where that change begins.
"""

from dataclasses import replace
import math
from typing import NamedTuple, Optional

import numpy as np
from scipy.interpolate import CubicSpline

from vts_control.core.errors import PreviewError
from vts_control.core.tone_blend import fit_blend, takeover_fraction
from vts_control.core.tone_estimation import Tone
from vts_control.core.tone_fit import fit_tones, predict, spectral_peaks, unsteady

#: A planned window is steady if its amplitudes agree to 0.5 % between its halves and the
#: fit leaves less than 1e-4 of the amplitude (the plan is exact, not measured).
EXACT_STEADY, EXACT_FLOOR = 5e-3, 1e-4
#: A plan is still from where it stays within this fraction of its travel of its last point
STILL = 1e-6
#: A plan whose end is inside a change (a fade into a stop, a blend still going on at its
#: horizon) is read without its last this many seconds, the shortest cut that reads (s)
END_CUTS = (0.5, 1.0, 1.5, 2.0)


class Takeover(NamedTuple):
    """From ``time`` (s) on, ``tone`` carries the most power (None: no motion)."""

    time: float
    tone: Optional[Tone]


def _steady_fit(t, x, limits, at_end, periods=2.0):
    """Fit ``periods`` at one end of the plan; return (fit, times, dominant) or None."""
    band = (limits.min_frequency, limits.max_frequency)
    span = min(2.0, float(t[-1] - t[0]))
    n = int(round(span * limits.rate))
    part = slice(t.size - n, t.size) if at_end else slice(0, n)
    peaks = spectral_peaks(x[part], limits.rate, band)
    if peaks.size == 0:
        return None
    n = min(n, max(8, int(round(periods / float(peaks[0]) * limits.rate))))
    part = slice(t.size - n, t.size) if at_end else slice(0, n)
    tt, xx = t[part], x[part]
    centre = 0.5 * (tt[0] + tt[-1])
    fit = fit_tones(tt - centre, xx, peaks, band, tolerance=1e-8)
    keep = fit.amplitudes >= 0.02 * np.max(fit.amplitudes)
    fit = fit_tones(tt - centre, xx, fit.frequencies[keep], band, tolerance=1e-8)
    dominant = int(np.argmax(fit.amplitudes))
    if unsteady(fit, tt - centre, xx, dominant, limits.rate, band, EXACT_STEADY, EXACT_FLOOR):
        return None
    return fit, centre, dominant


def sampled_takeovers(plan, limits, current):
    """
    Find the motion a checked plan ends in and when it takes over (module docstring).

    A plan that neither settles nor sweeps at its end is read without that end
    (:data:`END_CUTS`) before it is refused.
    """
    try:
        return _takeovers(plan, limits, current)
    except PreviewError:
        for seconds in END_CUTS:
            part = _until(plan, plan.times[-1] - seconds, limits.min_horizon)
            if part is None:
                break
            try:
                return _takeovers(part, limits, current)
            except PreviewError:
                continue
        raise


def _until(plan, end, min_horizon):
    """Return the plan's points up to ``end`` (s); None if they span less than min_horizon."""
    times = np.asarray(plan.times, dtype=float)
    keep = times <= end + 1e-9
    if times[keep][-1] - times[0] < min_horizon:
        return None
    return replace(plan, times=tuple(times[keep]),
                   positions=tuple(np.asarray(plan.positions, dtype=float)[keep]))


def _takeovers(plan, limits, current):
    times = np.asarray(plan.times, dtype=float)
    grid = np.arange(math.ceil(times[0] * limits.rate), math.floor(times[-1] * limits.rate) + 1)
    t = grid / limits.rate
    # cubic: linear interpolation of 100 Hz points is 0.3 % off at 2.5 Hz, too coarse for
    # telling where a planned (exact) motion changes
    x = CubicSpline(times, np.asarray(plan.positions, dtype=float))(t)
    if float(np.var(x)) < 1e-14:
        return [Takeover(float(times[0]), None)]
    points = np.asarray(plan.positions, dtype=float)
    travel = np.abs(points - points[-1])
    last = int(np.nonzero(travel > STILL * np.max(travel))[0][-1]) if np.any(travel) else 0
    if last + 2 < times.size:         # the plan ends still: its motion, then no motion
        stops = float(times[last + 1])
        return _before_stop(plan, limits, current, stops) + [Takeover(stops, None)]
    horizon = float(t[-1] - t[0])
    end = _steady_fit(t, x, limits, at_end=True)
    if end is None:
        sweep = _sweep(t, x, limits)
        if sweep is not None:
            return sweep
        # a plan that ends soon after a blend: one period of exact points fits its tone
        end = _steady_fit(t, x, limits, at_end=True, periods=1.0)
        if end is None:
            raise PreviewError('horizon', horizon, 'the planned motion neither settles nor '
                               'sweeps steadily within it: plan further ahead')
    fit, _, k = end
    tone = Tone(float(fit.frequencies[k]), float(fit.amplitudes[k]), math.nan, 1.0)
    if horizon * tone.frequency < limits.min_periods:
        raise PreviewError('horizon', horizon, f'must hold {limits.min_periods:g} periods of '
                           f'the {tone.frequency:.3g} Hz tone: at least '
                           f'{limits.min_periods / tone.frequency:.3g} s')
    start = _steady_fit(t, x, limits, at_end=False)
    if start is not None:
        old = Tone(float(start[0].frequencies[start[2]]), float(start[0].amplitudes[start[2]]),
                   math.nan, 1.0)
    else:                        # the plan begins inside the change: a sweep into its end,
        settled = _settled(t, x, end)                 # or from the present tone
        sweep = _sweep_into(t, x, limits, settled)
        if sweep is not None:
            return sweep + [Takeover(settled, tone)]
        old = current
    if old is None or abs(old.frequency / tone.frequency - 1.0) < 0.01:
        return [Takeover(float(times[0]), tone)]
    return [Takeover(float(times[0]), old), Takeover(_takeover_time(t, x, start, end, old),
                                                     tone)]


def _before_stop(plan, limits, current, stops):
    """Return the takeovers of the part of a plan that moves (the present tone if short)."""
    part = _until(plan, stops, limits.min_horizon)
    if part is not None:
        try:
            return sampled_takeovers(part, limits, current)
        except PreviewError:      # inside its change up to the stop (a long blend into it)
            pass
    return [Takeover(float(plan.times[0]), current)] if current is not None else []


def _sweep(t, x, limits, hop=0.1):
    """
    Follow a plan that sweeps (a chirp): the tone at the centre of each two-period window.

    Each window, from the plan's end back, is fitted with a linear frequency change; the
    sweep begins after the first that leaves more than 1 % of its amplitude (a blend into
    it, say); if the last window does, the plan is no sweep (None: a blend of steady
    motions leaves far more, a sweep that changes its rate a little less).
    """
    band = (limits.min_frequency, limits.max_frequency)
    peaks = spectral_peaks(x[-int(round(min(2.0, t[-1] - t[0]) * limits.rate)):],
                           limits.rate, band)
    if peaks.size == 0:
        return None
    n = min(t.size, int(round(2.0 / float(peaks[0]) * limits.rate)))
    out, guess = [], [float(peaks[0])]
    for first in range(t.size - n, -1, -max(1, int(round(hop * limits.rate)))):
        tt, xx = t[first:first + n], x[first:first + n]
        centre = 0.5 * (tt[0] + tt[-1])
        fit = fit_tones(tt - centre, xx, guess, band, chirp=True, tolerance=1e-8)
        amplitude = float(fit.amplitudes[0])
        if float(np.std(fit.residual)) > 1e-2 * amplitude:
            break                 # the sweep begins after this window (or there is none)
        guess = [float(fit.frequencies[0])]
        out.append(Takeover(centre, Tone(guess[0], amplitude, math.nan, 1.0)))
    return out[::-1] or None


def _settled(t, x, end):
    """Return when the plan's end motion (``end``, a :func:`_steady_fit`) holds from on."""
    fit, centre, k = end
    after = np.abs(x - predict(fit, t - centre)) <= 1e-3 * float(fit.amplitudes[k])
    return float(t[np.nonzero(~after)[0][-1]]) if np.any(~after) else float(t[0])


def _sweep_into(t, x, limits, settled, hop=0.1):
    """
    Return the takeovers of a plan that sweeps from its start until its end motion holds.

    ``settled``: when that motion holds from on (:func:`_settled`). None if the part before
    it is no sweep all along (a blend's last periods may fit a chirp: the sweep must begin
    with the plan).
    """
    before = t <= settled
    if before.sum() < 8:
        return None
    sweep = _sweep(t[before], x[before], limits, hop)
    if sweep is None or sweep[0].time - t[0] > 1.0 / sweep[0].tone.frequency + hop + 1e-6:
        return None
    return sweep


def _takeover_time(t, x, start, end, old_tone):
    """
    When the end motion takes over: from the blend model fitted between the two motions.

    The old motion's prediction fails from the blend's start on, the new one's holds from
    its end; the blend model (held tones stopping or going on) refines both and weighs the
    amplitudes (:func:`~vts_control.core.tone_blend.takeover_fraction`).
    """
    fit, _, k = end
    scale = float(fit.amplitudes[k])
    settled = _settled(t, x, end)
    if old_tone is None:
        return settled
    if start is not None:
        old, old_centre, j = start
        fails = np.abs(x - predict(old, t - old_centre)) > 1e-3 * scale
        begins = float(t[np.argmax(fails)]) if np.any(fails) else float(t[0])
        held = [float(old.frequencies[j])] + [float(f) for i, f in enumerate(old.frequencies)
                                              if i != j]
    else:
        begins, held = float(t[0]), [old_tone.frequency]
    new = [float(f) for f in fit.frequencies if np.min(np.abs(np.array(held) - f)) > 0.01 * f]
    ramp = min(max(settled - begins, 0.2), 2.0)
    best = None
    for continued in (False, True):
        if not new and not continued:
            continue
        blend = fit_blend(t, x, held, new, begins, ramp, (0.05, 60.0), continued=continued)
        if best is None or blend.rms < best.rms:
            best = blend
    if best is None or best.rms > 1e-2 * scale:
        return 0.5 * (begins + settled)
    return best.start + best.ramp * takeover_fraction(old_tone.amplitude, scale)
