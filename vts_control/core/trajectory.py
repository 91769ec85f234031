"""
Desired link trajectories q_l,d(t) with analytic derivatives up to the 4th.

Eq. (5) needs qdd_l,d and eq. (6) needs the second derivative of (5), so the controller and
the energy analysis need q_l,d ... q_l,d^(4). A multisine is
``q(t) = offset + sum_i A_i sin(2 pi f_i t + phi_i)`` (A in rad, f in Hz, phi in rad).
"""

from dataclasses import dataclass
import math
from typing import Tuple

import numpy as np
from scipy.optimize import brentq

from vts_control.core.errors import ParameterError

MAX_DERIVATIVE = 4


def sine_derivatives(amplitude, omega, angle, order=MAX_DERIVATIVE):
    """
    Stack of d^k/dt^k [A sin(angle(t))] for k = 0..order with angle = omega t + phase.

    Broadcasts over ``amplitude``, ``omega`` and ``angle``; the first axis of the result is k.
    Uses d^k/dt^k sin(wt + p) = w^k sin(wt + p + k pi/2). A float ``angle`` gives a list of
    floats, computed with :mod:`math`.
    """
    if isinstance(angle, float):
        sin, cos = math.sin(angle), math.cos(angle)
        cycle = (sin, cos, -sin, -cos)
        return [amplitude * omega ** k * cycle[k % 4] for k in range(order + 1)]
    sin, cos = np.sin(angle), np.cos(angle)
    cycle = (sin, cos, -sin, -cos)
    return np.stack([amplitude * omega ** k * cycle[k % 4] for k in range(order + 1)])


@dataclass(frozen=True)
class SineComponent:
    """One tone: amplitude (rad), frequency (Hz) and phase (rad)."""

    amplitude: float
    frequency: float
    phase: float = 0.0

    def __post_init__(self):
        """Refuse non-finite values, negative amplitudes and non-positive frequencies."""
        for name in ('amplitude', 'frequency', 'phase'):
            value = getattr(self, name)
            if not math.isfinite(value):
                raise ParameterError(name, value, 'must be finite')
        if self.amplitude < 0.0:
            raise ParameterError('amplitude', self.amplitude, 'must be >= 0 rad')
        if self.frequency <= 0.0:
            raise ParameterError('frequency', self.frequency, 'must be > 0 Hz')

    @property
    def omega(self):
        """Angular frequency in rad/s."""
        return 2.0 * math.pi * self.frequency


@dataclass(frozen=True)
class Multisine:
    """A sum of sines plus an offset (rad)."""

    components: Tuple[SineComponent, ...]
    offset: float = 0.0

    def __post_init__(self):
        """Refuse an empty component list and a non-finite offset."""
        object.__setattr__(self, 'components', tuple(self.components))
        if not self.components:
            raise ParameterError('components', [], 'at least one component is needed')
        if not math.isfinite(self.offset):
            raise ParameterError('offset', self.offset, 'must be finite')

    @classmethod
    def sine(cls, amplitude, frequency, phase=0.0, offset=0.0):
        """Single sine ``offset + amplitude sin(2 pi frequency t + phase)``."""
        return cls((SineComponent(amplitude, frequency, phase),), offset)

    def derivatives(self, t, order=MAX_DERIVATIVE):
        """Array of shape (order + 1, len(t)): q, qdot, ..., q^(order) at times ``t`` (s)."""
        if not 0 <= order <= MAX_DERIVATIVE:
            raise ParameterError('order', order, f'must be in [0, {MAX_DERIVATIVE}]')
        t = np.atleast_1d(np.asarray(t, dtype=float))
        out = np.zeros((order + 1, t.size))
        out[0] = self.offset
        for component in self.components:
            out += sine_derivatives(component.amplitude, component.omega,
                                    component.omega * t + component.phase, order)
        return out

    def at(self, t):
        """Return (q, qdot, ..., q^(4)) at one time ``t`` (s) as floats (the per-step path)."""
        out = [self.offset, 0.0, 0.0, 0.0, 0.0]
        for component in self.components:
            omega = component.omega
            values = sine_derivatives(component.amplitude, omega,
                                      omega * float(t) + component.phase)
            for k in range(MAX_DERIVATIVE + 1):
                out[k] += values[k]
        return tuple(out)

    @property
    def dominant(self):
        """Return the component with the most signal power (A^2 / 2), as the paper selects it."""
        return max(self.components, key=lambda c: c.amplitude)

    @property
    def dominant_period(self):
        """Period in s of the dominant component."""
        return 1.0 / self.dominant.frequency

    def velocity_reversals(self, t_start, t_end, resolution=None):
        """
        Find the times in (t_start, t_end) where qdot_l changes sign (the link reverses).

        Sign changes are bracketed on a grid of ``resolution`` s (default: 1/64 of the
        fastest period) and refined with Brent's method to machine precision.
        """
        if resolution is None:
            resolution = 1.0 / (64.0 * max(c.frequency for c in self.components))
        count = max(2, int(math.ceil((t_end - t_start) / resolution)) + 1)
        grid = np.linspace(t_start, t_end, count)
        velocity = self.derivatives(grid, order=1)[1]

        def qdot(time):
            return float(self.derivatives(time, order=1)[1, 0])

        signs = np.sign(velocity)
        reversals = [float(grid[i]) for i in range(1, count - 1)
                     if signs[i] == 0.0 and signs[i - 1] * signs[i + 1] < 0.0]
        for i in np.nonzero(signs[:-1] * signs[1:] < 0.0)[0]:
            reversals.append(brentq(qdot, grid[i], grid[i + 1], xtol=1e-14, rtol=1e-14))
        reversals.sort()
        return np.array(reversals)
