"""
The reference pieces a start enters by: out of the measured link motion (no rclpy).

A start (:class:`~vts_control.core.reference_generator.ReferenceGenerator`) continues the
motion it measures: as the harmonic motion that matches it (:class:`Oscillation`), or
brought to rest by a polynomial (:class:`Braking`). The first reference then equals the
measured motion (the polynomial up to the 4th derivative), so eq. (6) gives the torque the
drive is already applying.
"""

import math

import numpy as np

from vts_control.core.reference import derivative_coefficients, evaluate, falling
from vts_control.core.trajectory import MAX_DERIVATIVE, sine_derivatives


class Braking:
    """
    Bring a moving link to rest with a polynomial over [t0, t0 + duration].

    It starts with the given derivatives (q, qdot, qdd, q3, q4: a polynomial of degree 8)
    and ends at rest (derivatives 1..4 zero), then holds.
    """

    def __init__(self, start, t0, duration):
        """``start`` = (q, qdot, ...) at ``t0``; at rest after ``duration`` s."""
        given = [float(x) / math.factorial(i) for i, x in enumerate(start)]
        n = len(given)
        self.t0, self.duration = float(t0), float(duration)
        span = self.duration
        degrees = range(n, n + MAX_DERIVATIVE)
        matrix = np.array([[falling(i, k) * span ** (i - k) for i in degrees]
                           for k in range(1, MAX_DERIVATIVE + 1)])
        rhs = -np.array([sum(falling(i, k) * given[i] * span ** (i - k)
                             for i in range(k, n)) for k in range(1, MAX_DERIVATIVE + 1)])
        self.coefficients = np.concatenate([given, np.linalg.solve(matrix, rhs)])
        self.stack = derivative_coefficients(self.coefficients)

    def derivatives(self, t):
        """Return the polynomial's q..q^(4) at ``t`` (at rest after the end)."""
        if t - self.t0 > self.duration:
            return (evaluate(self.stack[:1], self.duration)[0], 0.0, 0.0, 0.0, 0.0)
        return tuple(evaluate(self.stack, max(t - self.t0, 0.0)))


class Oscillation:
    """A harmonic motion ``centre + a cos(w (t - t0)) + b sin(w (t - t0))`` (rad, rad/s)."""

    def __init__(self, centre, cosine, sine, omega, t0):
        """Oscillate about ``centre`` at ``omega`` rad/s from ``t0``."""
        self.centre, self.omega, self.t0 = float(centre), float(omega), float(t0)
        self.amplitude = math.hypot(cosine, sine)
        self.phase = math.atan2(cosine, sine)

    @classmethod
    def fit(cls, motion, t0):
        """
        Return the oscillation matching (q, qdot, qdd, q3, q4) at ``t0``, or None.

        Harmonic motion has q3 = -w^2 qdot and q4 = -w^2 qdd: w^2 is their least-squares
        fit, well conditioned at a turning point (qdot ~ 0, where q3 / qdot alone is noise:
        a restart there gave 3.5 Hz for a 1.6 Hz motion and 5x the torque) as at a zero
        crossing (qdd ~ 0); then qdd = -w^2 (q - centre).
        """
        q, v, a, j, s = (float(x) for x in motion[:5])
        weight = v * v + a * a
        if weight < 1e-6:
            return None
        square = -(j * v + s * a) / weight
        if not (2.0 * math.pi * 0.05) ** 2 <= square <= (2.0 * math.pi * 20.0) ** 2:
            return None
        omega = math.sqrt(square)
        centre = q + a / square
        return cls(centre, q - centre, v / omega, omega, t0)

    def derivatives(self, t):
        """Return q..q^(4) at ``t``."""
        out = sine_derivatives(self.amplitude, self.omega,
                               self.omega * (float(t) - self.t0) + self.phase)
        out[0] += self.centre
        return tuple(out)
