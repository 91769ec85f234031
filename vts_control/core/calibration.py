"""
Calibration of the rod map (Figure 4): free oscillations with the drive locked.

With the drive held, the link is a single-mass oscillator whose frequency is the
antiresonance of eq. (2); measuring it at several bearing positions gives K_s(q_s) =
I_l omega^2 - m g l and, by least squares on K_s = G I_t / q_s (11), the rod's G I_t. The
table is written to YAML and used by the stiffness controller instead of eq. (11).
"""

from dataclasses import dataclass
from typing import Tuple

import numpy as np
from vts_control.core.errors import ConfigFileError
import yaml


def oscillation_frequency(times, samples):
    """
    Frequency (Hz) of a decaying free oscillation: zero crossings of the de-meaned signal.

    ``times`` (s) are the samples' stamps: a lost sample is a longer step, not a shorter period.
    """
    t, x = np.asarray(times, dtype=float), np.asarray(samples, dtype=float)
    x = x - np.mean(x)
    up = np.nonzero((x[:-1] < 0.0) & (x[1:] >= 0.0))[0]
    if up.size < 3:
        raise ValueError(f'only {up.size} upward zero crossings: no oscillation to measure')
    # sub-sample crossing times by linear interpolation between the two stamps
    crossings = t[up] + (t[up + 1] - t[up]) * x[up] / (x[up] - x[up + 1])
    return float((up.size - 1) / (crossings[-1] - crossings[0]))


@dataclass(frozen=True)
class Calibration:
    """A measured map: active lengths (m, increasing) and their stiffnesses (N*m/rad)."""

    lengths: Tuple[float, ...]
    stiffnesses: Tuple[float, ...]

    def __post_init__(self):
        """Refuse fewer than 3 points, non-increasing lengths or a non-monotonic map."""
        q, k = np.asarray(self.lengths), np.asarray(self.stiffnesses)
        if q.size < 3 or q.size != k.size:
            raise ConfigFileError(f'calibration: {q.size} lengths and {k.size} stiffnesses; '
                                  f'at least 3 pairs are needed')
        if not (np.all(np.isfinite(q)) and np.all(np.isfinite(k)) and np.all(q > 0)
                and np.all(k > 0)):
            raise ConfigFileError('calibration: lengths (m) and stiffnesses (N*m/rad) must be '
                                  'finite and > 0')
        if np.any(np.diff(q) <= 0) or np.any(np.diff(k) >= 0):
            raise ConfigFileError('calibration: lengths must increase and stiffnesses decrease '
                                  '(K_s = G I_t / q_s); check the units (m, N*m/rad)')

    def length_for(self, stiffness):
        """Active length (m) for a stiffness by interpolation in 1/K (linear for eq. (11))."""
        inverse = 1.0 / np.asarray(self.stiffnesses)
        return float(np.interp(1.0 / stiffness, inverse, self.lengths))

    def stiffness_for(self, length):
        """Stiffness (N*m/rad) at an active length (m): the inverse of :meth:`length_for`."""
        inverse = 1.0 / np.asarray(self.stiffnesses)
        return float(1.0 / np.interp(length, self.lengths, inverse))

    @property
    def torsional_rigidity(self):
        """Least-squares G I_t (N*m^2) of K_s = G I_t / q_s through the points."""
        x = 1.0 / np.asarray(self.lengths)
        return float(np.dot(x, self.stiffnesses) / np.dot(x, x))


class RodMap:
    """
    Active length <-> stiffness of the rod: eq. (11) with the rod's G I_t, or a measured table.

    One map for everything a controller derives from it (targets, the present stiffness, the
    bearing's travel, what it publishes), so that with ``calibration_file`` none of them is
    the nominal eq. (11) while the others are the table. ``rigidity`` is the G I_t of the
    rod's push (the table's least-squares fit).
    """

    def __init__(self, rod, calibration=None):
        """Map of ``rod`` (eq. (11)), or of ``calibration`` (a :class:`Calibration`) if given."""
        self.rod, self.calibration = rod, calibration
        self.rigidity = (calibration.torsional_rigidity if calibration is not None
                         else rod.torsional_rigidity)

    def stiffness(self, length):
        """Return K_s (N*m/rad) at the active length ``length`` (m)."""
        if self.calibration is not None:
            return self.calibration.stiffness_for(length)
        return self.rod.torsional_rigidity / length

    def length(self, stiffness):
        """Return the active length q_s (m) that gives ``stiffness`` (N*m/rad)."""
        if self.calibration is not None:
            return self.calibration.length_for(stiffness)
        return self.rod.torsional_rigidity / stiffness


def save_calibration(calibration, frequencies, path):
    """Write the table (and the fitted G I_t) to YAML."""
    document = {'calibration': {
        'units': {'bearing_position': 'm', 'stiffness': 'N*m/rad', 'frequency': 'Hz'},
        'torsional_rigidity_fit': float(calibration.torsional_rigidity),
        'points': [{'bearing_position': float(q), 'stiffness': float(k), 'frequency': float(f)}
                   for q, k, f in zip(calibration.lengths, calibration.stiffnesses,
                                      frequencies)]}}
    with open(path, 'w', encoding='utf-8') as stream:
        yaml.safe_dump(document, stream, sort_keys=False)


def load_calibration(path):
    """Read a calibration YAML written by :func:`save_calibration`, with validation."""
    try:
        with open(path, encoding='utf-8') as stream:
            document = yaml.safe_load(stream)
        points = document['calibration']['points']
        units = document['calibration'].get('units', {})
        if (units.get('bearing_position', 'm') != 'm'
                or units.get('stiffness', 'N*m/rad') != 'N*m/rad'):
            raise ConfigFileError(f'{path}: units must be m and N*m/rad, got {units}')
        pairs = sorted((float(p['bearing_position']), float(p['stiffness'])) for p in points)
    except OSError as error:
        raise ConfigFileError(f'{path}: cannot read calibration ({error.strerror})') from None
    except (KeyError, TypeError, ValueError, yaml.YAMLError) as error:
        raise ConfigFileError(f'{path}: not a calibration table ({error})'.replace('\n', ' '))\
            from None
    return Calibration(tuple(q for q, _ in pairs), tuple(k for _, k in pairs))
