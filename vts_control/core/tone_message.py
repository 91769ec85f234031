"""
The dominant-tone message and its check at the edge (no rclpy).

``dominant_tone`` is a ``sensor_msgs/JointState`` whose ``name`` lists the fields and whose
``position`` holds their values: ``frequency`` [Hz], ``amplitude`` [rad], ``phase`` [rad, at
the window's end], ``power_share``, ``confidence``, ``valid`` (0: not enough data / no
tone). A message that lacks a field, holds a non-finite value where it is valid, or a
frequency outside (0, 20] Hz is refused with the field, the value and the limit.
"""

import math

from vts_control.core.errors import VtsError
from vts_control.core.tone_estimation import Tone

TONE_NAMES = ('frequency', 'amplitude', 'phase', 'power_share', 'confidence', 'valid')
MAX_FREQUENCY = 20.0


class ToneRejected(VtsError):
    """A dominant-tone message that must not reach the stiffness law."""


def check_tone(names, values):
    """Return (Tone or None if not valid, confidence); raise :class:`ToneRejected`."""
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
        return None, 0.0
    for name in TONE_NAMES:
        if not math.isfinite(fields[name]):
            raise ToneRejected(f'{name} = {fields[name]!r} is not finite')
    frequency = fields['frequency']
    if not 0.0 < frequency <= MAX_FREQUENCY:
        raise ToneRejected(f'frequency = {frequency:g} Hz is outside (0, {MAX_FREQUENCY:g}] Hz')
    if fields['amplitude'] < 0.0:
        raise ToneRejected(f'amplitude = {fields["amplitude"]:g} rad must be >= 0')
    if not 0.0 <= fields['confidence'] <= 1.0:
        raise ToneRejected(f'confidence = {fields["confidence"]:g} is outside [0, 1]')
    tone = Tone(frequency, fields['amplitude'], fields['phase'],
                min(max(fields['power_share'], 0.0), 1.0))
    return tone, fields['confidence']
