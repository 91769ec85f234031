"""
Preview: the motion the link controller is about to execute, and when its tone takes over.

The link controller knows what is coming: a multisine document's tones exactly (with its
start time and blend ramp), or a sampled trajectory's future points. A
:class:`PlannedReference` carries either, as plain data the node fills from its command:
future times and positions over a horizon, and optionally the new motion's exact tones with
the start and ramp of its blend. :func:`takeovers` turns it into the times at which a
tone takes over the motion (from then on it carries the most power) and that tone, so the
stiffness schedule (:mod:`vts_control.core.stiffness_schedule`) can start the bearing
early enough to arrive then.

- Exact tones: the new motion's tone with the most power; in the blend
  ``q = (1 - s) q_old + s q_new`` it takes over where ``s A_new`` reaches ``(1 - s) A_old``
  (the midpoint of a blend between equal amplitudes).
- Sampled points: the motion the plan ends in (a joint fit of its last two periods,
  :func:`vts_control.core.tone_fit.fit_tones`) and, if the plan begins in another (or the
  present tone differs), when the new one takes over: the blend model fitted between them
  (the old motion's prediction fails from the blend's start, the new one's holds from its
  end). One change per plan: the one it ends in (the node refreshes the plan as it slides).
  A plan that sweeps (a chirp) gives the tone at the centre of each window of two periods
  (fitted with a linear frequency change), every 0.1 s.

A preview with NaN or inf, times that do not increase, a negative or absurd frequency, or a
horizon too short to resolve its tone is refused with :class:`PreviewError` naming the
value and the limit; the caller keeps its last good target.
"""

from dataclasses import dataclass
import math
from typing import NamedTuple, Optional, Tuple

import numpy as np
from scipy.interpolate import CubicSpline

from vts_control.core.errors import PreviewError
from vts_control.core.parameters import ParameterSpec, validate_fields
from vts_control.core.tone_blend import fit_blend, takeover_fraction
from vts_control.core.tone_estimation import Tone
from vts_control.core.tone_fit import fit_tones, predict, spectral_peaks, unsteady

#: A planned window is steady if its amplitudes agree to 0.5 % between its halves and the
#: fit leaves less than 1e-4 of the amplitude (the plan is exact, not measured).
EXACT_STEADY, EXACT_FLOOR = 5e-3, 1e-4

PREVIEW_SPEC = {
    'min_horizon': ParameterSpec(0.5, 's', 0.01, 60.0, 'shortest planned horizon accepted'),
    'max_spacing': ParameterSpec(0.02, 's', 1e-4, 1.0, 'largest step between planned points'),
    'min_frequency': ParameterSpec(0.2, 'Hz', 0.01, 100.0, 'lowest planned tone accepted'),
    'max_frequency': ParameterSpec(20.0, 'Hz', 0.02, 500.0, 'highest planned tone accepted'),
    'min_periods': ParameterSpec(
        1.5, '1', 0.5, 100.0, 'periods of its dominant tone a sampled plan must span'),
    'max_ramp': ParameterSpec(60.0, 's', 0.0, 3600.0, 'longest blend ramp accepted'),
    'rate': ParameterSpec(200.0, 'Hz', 10.0, 5000.0, 'grid the planned points are analysed on'),
}


@dataclass(frozen=True)
class PreviewLimits:
    """What a preview must satisfy (see :data:`PREVIEW_SPEC`)."""

    min_horizon: float = PREVIEW_SPEC['min_horizon'].default
    max_spacing: float = PREVIEW_SPEC['max_spacing'].default
    min_frequency: float = PREVIEW_SPEC['min_frequency'].default
    max_frequency: float = PREVIEW_SPEC['max_frequency'].default
    min_periods: float = PREVIEW_SPEC['min_periods'].default
    max_ramp: float = PREVIEW_SPEC['max_ramp'].default
    rate: float = PREVIEW_SPEC['rate'].default

    def __post_init__(self):
        """Validate against :data:`PREVIEW_SPEC`."""
        validate_fields(self, PREVIEW_SPEC)


@dataclass(frozen=True)
class PlannedReference:
    """
    The planned q_l,d: ``times`` (absolute, s) and ``positions`` (rad) over the horizon.

    The points should begin a little before the present (the link controller evaluates its
    present piece there too, e.g. one second back): the motion before a change is what
    tells where the change begins.

    Optionally the new motion's exact ``tones`` ((frequency Hz, amplitude rad) pairs) with
    the ``start`` (s) and ``ramp`` (s) of its blend and its ``duration`` (s, inf: endless).
    """

    times: Tuple[float, ...] = ()
    positions: Tuple[float, ...] = ()
    tones: Tuple[Tuple[float, float], ...] = ()
    start: float = math.nan
    ramp: float = 0.0
    duration: float = math.inf


class Takeover(NamedTuple):
    """From ``time`` (s) on, ``tone`` carries the most power (None: no motion)."""

    time: float
    tone: Optional[Tone]


def _finite(name, value):
    if not math.isfinite(value):
        raise PreviewError(name, value, 'must be finite')
    return value


def check_preview(plan, limits=PreviewLimits()):
    """Refuse an unusable plan with :class:`PreviewError` (value and limit); return it."""
    for i, (frequency, amplitude) in enumerate(plan.tones):
        _finite(f'tones[{i}].frequency', frequency)
        if not limits.min_frequency <= frequency <= limits.max_frequency:
            raise PreviewError(f'tones[{i}].frequency', frequency,
                               f'allowed range is [{limits.min_frequency:g}, '
                               f'{limits.max_frequency:g}] Hz')
        if not (_finite(f'tones[{i}].amplitude', amplitude) >= 0.0):
            raise PreviewError(f'tones[{i}].amplitude', amplitude, 'must be >= 0 rad')
    if plan.tones:
        _finite('start', plan.start)
        if not 0.0 <= _finite('ramp', plan.ramp) <= limits.max_ramp:
            raise PreviewError('ramp', plan.ramp, f'allowed range is [0, {limits.max_ramp:g}] s')
        if not plan.duration > 0.0:
            raise PreviewError('duration', plan.duration, 'must be > 0 s (inf: endless)')
        return plan
    times = np.asarray(plan.times, dtype=float)
    positions = np.asarray(plan.positions, dtype=float)
    if times.size < 2 or positions.size != times.size:
        raise PreviewError('points', f'{times.size} times, {positions.size} positions',
                           'at least 2 of each, as many positions as times')
    for name, values in (('times', times), ('positions', positions)):
        bad = np.nonzero(~np.isfinite(values))[0]
        if bad.size:
            _finite(f'{name}[{bad[0]}]', float(values[bad[0]]))
    steps = np.diff(times)
    if np.any(steps <= 0.0) or np.max(steps) > limits.max_spacing:
        i = int(np.argmax((steps <= 0.0) | (steps > limits.max_spacing)))
        raise PreviewError(f'times[{i + 1}] - times[{i}]', float(steps[i]),
                           f'must be in (0, {limits.max_spacing:g}] s')
    horizon = float(times[-1] - times[0])
    if horizon < limits.min_horizon:
        raise PreviewError('horizon', horizon, f'must be at least {limits.min_horizon:g} s')
    return plan


def takeovers(plan, current=None, limits=PreviewLimits()):
    """
    Return the :class:`Takeover` list of a checked plan, earliest first.

    ``current``: the tone the motion has now (its amplitude weighs the old motion in an
    exact-tone blend; None: equal amplitudes assumed).
    """
    check_preview(plan, limits)
    if plan.tones:
        frequency, amplitude = max(plan.tones, key=lambda tone: tone[1])
        old = current.amplitude if current is not None else amplitude
        tone = Tone(float(frequency), float(amplitude), math.nan, 1.0) if amplitude > 0 else None
        return [Takeover(plan.start + plan.ramp * takeover_fraction(old, amplitude), tone)]
    return _sampled_takeovers(plan, limits, current)


def _steady_fit(t, x, limits, at_end):
    """Fit two periods at one end of the plan; return (fit, times, dominant) or None."""
    band = (limits.min_frequency, limits.max_frequency)
    span = min(2.0, float(t[-1] - t[0]))
    n = int(round(span * limits.rate))
    part = slice(t.size - n, t.size) if at_end else slice(0, n)
    peaks = spectral_peaks(x[part], limits.rate, band)
    if peaks.size == 0:
        return None
    n = min(n, max(8, int(round(2.0 / float(peaks[0]) * limits.rate))))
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


def _sampled_takeovers(plan, limits, current):
    """Find the motion the plan ends in and when it takes over (module docstring)."""
    times = np.asarray(plan.times, dtype=float)
    grid = np.arange(math.ceil(times[0] * limits.rate), math.floor(times[-1] * limits.rate) + 1)
    t = grid / limits.rate
    # cubic: linear interpolation of 100 Hz points is 0.3 % off at 2.5 Hz, too coarse for
    # telling where a planned (exact) motion changes
    x = CubicSpline(times, np.asarray(plan.positions, dtype=float))(t)
    if float(np.var(x)) < 1e-14:
        return [Takeover(float(times[0]), None)]
    horizon = float(t[-1] - t[0])
    end = _steady_fit(t, x, limits, at_end=True)
    if end is None:
        sweep = _sweep(t, x, limits)
        if sweep is None:
            raise PreviewError('horizon', horizon, 'the planned motion neither settles nor '
                               'sweeps steadily within it: plan further ahead')
        return sweep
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
    else:                        # the plan begins inside the change: the present tone
        old = current
    if old is not None and abs(old.frequency / tone.frequency - 1.0) < 0.01:
        return [Takeover(float(times[0]), tone)]
    return [Takeover(float(times[0]), old), Takeover(_takeover_time(t, x, start, end, old),
                                                     tone)]


def _sweep(t, x, limits, hop=0.1):
    """
    Follow a plan that sweeps (a chirp): the tone at the centre of each two-period window.

    Each window is fitted with a linear frequency change; if one of them leaves more than
    1 % of its amplitude the plan is no sweep (None: a blend of steady motions leaves far
    more, a sweep that changes its rate a little less).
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
            return None
        guess = [float(fit.frequencies[0])]
        out.append(Takeover(centre, Tone(guess[0], amplitude, math.nan, 1.0)))
    return out[::-1]


def _takeover_time(t, x, start, end, old_tone):
    """
    When the end motion takes over: from the blend model fitted between the two motions.

    The old motion's prediction fails from the blend's start on, the new one's holds from
    its end; the blend model (held tones stopping or going on) refines both and weighs the
    amplitudes (:func:`~vts_control.core.tone_blend.takeover_fraction`).
    """
    fit, centre, k = end
    scale = float(fit.amplitudes[k])
    after = np.abs(x - predict(fit, t - centre)) <= 1e-3 * scale
    settled = float(t[np.nonzero(~after)[0][-1]]) if np.any(~after) else float(t[0])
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
