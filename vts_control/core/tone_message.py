"""
The dominant-tone message and its check at the edge (no rclpy).

``dominant_tone`` is a ``sensor_msgs/JointState`` whose ``name`` lists the fields and whose
``position`` holds their values: ``frequency`` [Hz], ``amplitude`` [rad], ``phase`` [rad, at
the window's end], ``power_share``, ``confidence``, ``valid`` (0: not enough data / no
tone; ``phase`` and ``power_share`` may be NaN: unknown, as while a command's blend is
followed), and optionally ``frequency_sigma`` [Hz] and the coming tone of a command's blend:
``next_frequency`` [Hz], ``next_amplitude`` [rad], ``next_in`` [s after the stamp] (NaN:
none). A message that lacks a required field, holds a non-finite value where it is valid,
or a frequency outside (0, 20] Hz is refused with the field, the value and the limit.
"""

import math

from vts_control.core.errors import VtsError
from vts_control.core.tone_estimation import Tone, ToneEstimate

TONE_NAMES = ('frequency', 'amplitude', 'phase', 'power_share', 'confidence', 'valid')
OPTIONAL_NAMES = ('frequency_sigma', 'next_frequency', 'next_amplitude', 'next_in')
TONE_FIELDS = TONE_NAMES + OPTIONAL_NAMES
MAX_FREQUENCY = 20.0


class ToneRejected(VtsError):
    """A dominant-tone message that must not reach the stiffness law."""


def _frequency(name, value):
    if not 0.0 < value <= MAX_FREQUENCY:
        raise ToneRejected(f'{name} = {value:g} Hz is outside (0, {MAX_FREQUENCY:g}] Hz')
    return value


def check_tone(names, values, stamp=0.0):
    """Return the :class:`ToneEstimate` of a message stamped ``stamp`` (s); raise if bad."""
    if len(values) != len(names):
        raise ToneRejected(f'position has {len(values)} values for {len(names)} names')
    fields = {}
    for name, value in zip(names, values):
        if name in fields:
            raise ToneRejected(f'name {name!r} appears twice')
        fields[name] = float(value)
    missing = [name for name in TONE_NAMES if name not in fields]
    if missing:
        raise ToneRejected(f'entry {missing[0]!r} is missing (needs {", ".join(TONE_NAMES)})')
    if not fields['valid'] >= 0.5:
        return ToneEstimate(None, 0.0, 'no tone')
    for name in ('frequency', 'amplitude', 'confidence'):
        if not math.isfinite(fields[name]):
            raise ToneRejected(f'{name} = {fields[name]!r} is not finite')
    for name in ('phase', 'power_share'):
        if math.isinf(fields[name]):
            raise ToneRejected(f'{name} = {fields[name]!r} is not finite (NaN: unknown)')
    frequency = _frequency('frequency', fields['frequency'])
    if fields['amplitude'] < 0.0:
        raise ToneRejected(f'amplitude = {fields["amplitude"]:g} rad must be >= 0')
    if not 0.0 <= fields['confidence'] <= 1.0:
        raise ToneRejected(f'confidence = {fields["confidence"]:g} is outside [0, 1]')
    share = fields['power_share']
    tone = Tone(frequency, fields['amplitude'], fields['phase'],
                share if math.isnan(share) else min(max(share, 0.0), 1.0))
    sigma = fields.get('frequency_sigma', math.nan)
    if not (math.isnan(sigma) or 0.0 <= sigma < MAX_FREQUENCY):
        raise ToneRejected(f'frequency_sigma = {sigma!r} Hz is outside [0, {MAX_FREQUENCY:g})')
    following, at = None, math.nan
    coming = [fields.get(name, math.nan) for name in OPTIONAL_NAMES[1:]]
    if all(math.isfinite(value) for value in coming):
        if coming[1] < 0.0 or not 0.0 <= coming[2] <= 60.0:
            raise ToneRejected(f'next_amplitude = {coming[1]:g} rad, next_in = {coming[2]:g} '
                               f's: need an amplitude >= 0 and a time within [0, 60] s')
        following = Tone(_frequency('next_frequency', coming[0]), coming[1], 0.0, 1.0)
        at = stamp + coming[2]
    return ToneEstimate(tone, fields['confidence'], 'ok', frequency_sigma=sigma,
                        time=stamp, next_tone=following, next_time=at)
