"""
Trajectory commands: parsing and validation (no ROS types here; the node converts).

Two kinds, both validated against :class:`CommandLimits` before anything changes:

- a multisine document (YAML or JSON text): ``components`` (each ``amplitude_deg`` or
  ``amplitude_rad``, ``frequency`` in Hz, optional ``phase_deg``/``phase_rad``),
  ``offset_deg``/``offset_rad``, ``start`` (``now`` or a time in s), ``ramp`` (s),
  ``duration`` (s, or ``null`` for endless); or ``{stop: true}``;
- a sampled trajectory for joint ``link``: times from start and positions, optional
  velocities/accelerations (checked against the limits), interpolated by a quintic spline
  (:mod:`vts_control.core.sampled_trajectory`).

Every error names the field, the value and the limit.
"""

from dataclasses import dataclass
import json
import math
from typing import Optional

import numpy as np
from vts_control.core.document_limits import check_document, DocumentLimits, DocumentRejected
from vts_control.core.errors import VtsError
from vts_control.core.reference import Blend, Hold, Shifted, SplineTrajectory
from vts_control.core.trajectory import Multisine, SineComponent
import yaml


class CommandRejected(VtsError):
    """A trajectory command that fails validation; the message names the field."""


@dataclass(frozen=True)
class CommandLimits:
    """Limits a command must respect (SI: rad, rad/s, rad/s^2, Hz, s)."""

    position: float = math.radians(60.0)
    velocity: float = 10.0
    acceleration: float = 200.0
    max_frequency: float = 20.0
    max_components: int = 16
    max_points: int = 10000
    max_ramp: float = 60.0
    default_ramp: float = 1.0
    document: DocumentLimits = DocumentLimits()


@dataclass(frozen=True)
class MultisineCommand:
    """A validated multisine: start (None = now), blend-in ramp and duration (None = endless)."""

    multisine: Multisine
    start: Optional[float]
    ramp: float
    duration: Optional[float]
    kind = 'multisine'

    def reference(self, now, _tracked):
        """Return (t0, piece): the commanded motion, started at ``start`` or ``now``."""
        t0 = now if self.start is None else self.start
        piece = Shifted(self.multisine, t0)
        if self.duration is None:
            return t0, piece
        end = t0 + self.duration
        return t0, Blend(piece, Hold(float(piece.derivatives(end)[0])), end, self.ramp)


@dataclass(frozen=True)
class SplineCommand:
    """
    A validated sampled trajectory for the link, its spline built (at t0 = 0).

    ``times`` and ``positions`` are arrays (they cross process boundaries as buffers);
    ``echo`` is the serialized JointTrajectory that restores it (its stamp set on use).
    """

    times: np.ndarray
    positions: np.ndarray
    ramp: float
    spline: SplineTrajectory
    start: Optional[float] = None       # absolute start time (s); None: on arrival
    echo: bytes = b''
    kind = 'trajectory'

    def reference(self, now, _tracked):
        """Return (t0, the C^4 spline started at t0): ``start`` or ``now`` (no rebuild)."""
        t0 = now if self.start is None else self.start
        return t0, self.spline.started_at(t0)


@dataclass(frozen=True)
class StopCommand:
    """Blend to a hold at the current reference position over ``ramp`` s."""

    ramp: float
    kind = 'hold'

    def reference(self, now, tracked):
        """Return (now, a hold at ``tracked(now)``'s position: the reference's q_l,d)."""
        return now, Hold(tracked(now)[0])


def checked_number(value, field, unit):
    """Return ``value`` as a finite float, or raise CommandRejected naming ``field``."""
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise CommandRejected(f'{field} = {_short(value)}: must be a number in {unit}')
    try:
        value = float(value)
    except OverflowError:
        raise CommandRejected(f'{field} = {_short(value)}: too large for a float') from None
    if not math.isfinite(value):
        raise CommandRejected(f'{field} = {value!r}: must be finite')
    return value


def _short(value, width=40):
    """Return ``repr(value)`` cut to ``width`` characters (documents may hold anything)."""
    text = repr(value)
    return text if len(text) <= width else text[:width - 3] + '...'


def _angle(entry, name, field, required=True):
    """Read ``<name>_deg`` or ``<name>_rad`` (exactly one); return radians."""
    has_deg, has_rad = f'{name}_deg' in entry, f'{name}_rad' in entry
    if has_deg and has_rad:
        raise CommandRejected(f'{field}: give {name}_deg or {name}_rad, not both')
    if has_deg:
        return math.radians(checked_number(entry[f'{name}_deg'], f'{field}.{name}_deg', 'deg'))
    if has_rad:
        return checked_number(entry[f'{name}_rad'], f'{field}.{name}_rad', 'rad')
    if name in entry:
        raise CommandRejected(f'{field}.{name}: units must be explicit, use {name}_deg or '
                              f'{name}_rad')
    if required:
        raise CommandRejected(f'{field}.{name}_deg (or {name}_rad) is missing')
    return 0.0


def _ramp(document, limits, field='ramp'):
    if document.get(field) is None:
        return limits.default_ramp
    ramp = checked_number(document[field], field, 's')
    if not 0.0 <= ramp <= limits.max_ramp:
        raise CommandRejected(f'{field} = {ramp:g} s: allowed range is [0, {limits.max_ramp:g}] s')
    return ramp


_YAML_LOADER = getattr(yaml, 'CSafeLoader', yaml.SafeLoader)     # libyaml when present


def _load(text, limits):
    if not isinstance(text, str) or not text.strip():
        raise CommandRejected('document is empty: expected YAML or JSON')
    try:
        check_document(text, limits.document)
    except DocumentRejected as error:
        raise CommandRejected(str(error)) from None
    try:
        return json.loads(text)
    except ValueError:
        pass
    try:
        return yaml.load(text, Loader=_YAML_LOADER)
    except yaml.YAMLError as error:
        first = str(error).splitlines()[0]
        raise CommandRejected(f'document is not valid YAML or JSON: {first}') from None
    except (ValueError, TypeError, RecursionError, OverflowError) as error:
        raise CommandRejected(f'document cannot be read: {type(error).__name__}: '
                              f'{_short(str(error), 60)}') from None


KNOWN_KEYS = {'components', 'offset_deg', 'offset_rad', 'start', 'ramp', 'duration', 'stop'}
COMPONENT_KEYS = {'amplitude_deg', 'amplitude_rad', 'frequency', 'phase_deg', 'phase_rad'}


def parse_multisine(text, limits=CommandLimits()):
    """Parse and validate a multisine (or stop) document; return the command."""
    document = _load(text, limits)
    if not isinstance(document, dict):
        raise CommandRejected(f'document must be a mapping, got {type(document).__name__}')
    unknown = sorted(set(map(str, document)) - KNOWN_KEYS)
    if unknown:
        raise CommandRejected(f'{_short(unknown[0])}: unknown field; known: '
                              f'{", ".join(sorted(KNOWN_KEYS))}')
    if document.get('stop'):
        return StopCommand(_ramp(document, limits))
    components = document.get('components')
    if not isinstance(components, list) or not components:
        raise CommandRejected('components: a non-empty list of tones is required')
    if len(components) > limits.max_components:
        raise CommandRejected(f'components: {len(components)} tones, at most '
                              f'{limits.max_components} are allowed')
    tones = []
    for i, entry in enumerate(components):
        field = f'components[{i}]'
        if not isinstance(entry, dict):
            raise CommandRejected(f'{field} must be a mapping')
        extra = sorted(set(map(str, entry)) - COMPONENT_KEYS - {'amplitude', 'phase'})
        if extra:
            raise CommandRejected(f'{field}.{extra[0]!r}: unknown field')
        amplitude = _angle(entry, 'amplitude', field)
        if amplitude < 0.0:
            raise CommandRejected(f'{field}.amplitude = {amplitude:g} rad: must be >= 0')
        if 'frequency' not in entry:
            raise CommandRejected(f'{field}.frequency (Hz) is missing')
        frequency = checked_number(entry['frequency'], f'{field}.frequency', 'Hz')
        if not 0.0 < frequency <= limits.max_frequency:
            raise CommandRejected(f'{field}.frequency = {frequency:g} Hz: must be > 0 and '
                                  f'<= {limits.max_frequency:g} Hz')
        tones.append(SineComponent(amplitude, frequency, _angle(entry, 'phase', field, False)))
    offset = _angle(document, 'offset', 'offset', required=False)
    multisine = Multisine(tuple(tones), offset)
    _check_multisine_limits(multisine, limits)
    start = document.get('start', 'now')
    if start in (None, 'now'):
        start = None
    else:
        start = checked_number(start, 'start', 's (or "now")')
        if start < 0.0:
            raise CommandRejected(f'start = {start:g} s: must be >= 0 or "now"')
    duration = document.get('duration')
    if duration is not None:
        duration = checked_number(duration, 'duration', 's (or null for endless)')
        if duration <= 0.0:
            raise CommandRejected(f'duration = {duration:g} s: must be > 0 (or null)')
    return MultisineCommand(multisine, start, _ramp(document, limits), duration)


def _check_multisine_limits(multisine, limits):
    peak = abs(multisine.offset) + sum(c.amplitude for c in multisine.components)
    if peak > limits.position:
        raise CommandRejected(
            f'amplitude: |offset| + sum of amplitudes = {math.degrees(peak):.3g} deg exceeds '
            f'the joint limit {math.degrees(limits.position):.3g} deg')
    speed = sum(c.amplitude * c.omega for c in multisine.components)
    if speed > limits.velocity:
        raise CommandRejected(f'velocity: peak {speed:.3g} rad/s exceeds the limit '
                              f'{limits.velocity:g} rad/s')
    acceleration = sum(c.amplitude * c.omega ** 2 for c in multisine.components)
    if acceleration > limits.acceleration:
        raise CommandRejected(f'acceleration: peak {acceleration:.3g} rad/s^2 exceeds the '
                              f'limit {limits.acceleration:g} rad/s^2')
