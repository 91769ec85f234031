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
  (fitted with a linear frequency change), every 0.1 s (:mod:`vts_control.core.preview_points`).

A preview with NaN or inf, times that do not increase, a negative or absurd frequency, or a
horizon too short to resolve its tone is refused with :class:`PreviewError` naming the
value and the limit; the caller keeps its last good target.
"""

from dataclasses import dataclass
import math
from typing import Tuple

import numpy as np

from vts_control.core.errors import PreviewError
from vts_control.core.parameters import ParameterSpec, validate_fields
from vts_control.core.preview_points import sampled_takeovers, Takeover
from vts_control.core.tone_blend import takeover_fraction
from vts_control.core.tone_estimation import Tone

#: (s) rounding allowed on the spacing: stamps in ns become float seconds of a large time
SPACING_SLACK = 1e-9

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
    widest = limits.max_spacing + SPACING_SLACK
    if np.any(steps <= 0.0) or np.max(steps) > widest:
        i = int(np.argmax((steps <= 0.0) | (steps > widest)))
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
    return sampled_takeovers(plan, limits, current)
