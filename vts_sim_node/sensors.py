"""
Sensors of the simulated actuator: quantised optical encoders and driver-style velocities.

Positions are quantised to the encoder resolution (optionally with Gaussian noise in
counts, from a seeded generator so lock-step runs repeat exactly). Velocities are what a
motor driver reports: the backward difference of the quantised positions over the control
period, smoothed by a first-order low-pass filter.
"""

from dataclasses import dataclass
import math
import random

from vts_control.core.parameters import ParameterSpec, validate_fields

ENCODER_SPEC = {
    'link_counts_per_rev': ParameterSpec(65536.0, 'counts/rev', 4.0, 1e9,
                                         'link encoder resolution'),
    'drive_counts_per_rev': ParameterSpec(160000.0, 'counts/rev', 4.0, 1e9,
                                          'drive output encoder resolution'),
    'bearing_resolution': ParameterSpec(1e-6, 'm', 1e-9, 1e-2, 'bearing linear encoder step'),
    'noise_counts': ParameterSpec(0.0, 'counts', 0.0, 1e3,
                                  'standard deviation of encoder noise, in counts'),
    'velocity_cutoff': ParameterSpec(200.0, 'Hz', 0.1, 1e5,
                                     'cut-off of the driver velocity filter'),
}


@dataclass(frozen=True)
class EncoderConfig:
    """Encoder resolutions, noise and the velocity filter (see :data:`ENCODER_SPEC`)."""

    link_counts_per_rev: float = ENCODER_SPEC['link_counts_per_rev'].default
    drive_counts_per_rev: float = ENCODER_SPEC['drive_counts_per_rev'].default
    bearing_resolution: float = ENCODER_SPEC['bearing_resolution'].default
    noise_counts: float = ENCODER_SPEC['noise_counts'].default
    velocity_cutoff: float = ENCODER_SPEC['velocity_cutoff'].default
    seed: int = 0

    def __post_init__(self):
        """Validate against :data:`ENCODER_SPEC`."""
        validate_fields(self, ENCODER_SPEC, skip=('seed',))

    @property
    def steps(self):
        """Return the quantisation steps: link (rad), drive (rad), bearing (m)."""
        return (2.0 * math.pi / self.link_counts_per_rev,
                2.0 * math.pi / self.drive_counts_per_rev, self.bearing_resolution)


class Encoders:
    """Quantise positions and estimate velocities, one call per control period."""

    def __init__(self, config, period):
        """Prepare for a control ``period`` in s."""
        self.config = config
        self.period = period
        self.steps = config.steps
        self.alpha = 1.0 - math.exp(-2.0 * math.pi * config.velocity_cutoff * period)
        self.random = random.Random(config.seed)
        self.positions = None
        self.velocities = [0.0, 0.0, 0.0]

    def quantise(self, value, step):
        """Read ``value`` as the encoder would: nearest count, plus noise."""
        counts = value / step
        if self.config.noise_counts > 0.0:
            counts += self.random.gauss(0.0, self.config.noise_counts)
        return math.floor(counts + 0.5) * step

    def measure(self, link, drive, bearing):
        """Return the measured (positions, velocities) for true positions (rad, rad, m)."""
        positions = [self.quantise(v, s) for v, s in zip((link, drive, bearing), self.steps)]
        if self.positions is not None:
            for i in range(3):
                raw = (positions[i] - self.positions[i]) / self.period
                self.velocities[i] += self.alpha * (raw - self.velocities[i])
        self.positions = positions
        return tuple(positions), tuple(self.velocities)
