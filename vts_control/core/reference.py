"""
The link reference the controller tracks: trajectories, smooth blends and holds.

Every piece returns q_l,d and its derivatives 0..4 (eq. (5) feeds eq. (6)). A new command
blends in over a ramp with the smooth step ``s(u) = 126u^5 - 420u^6 + 540u^7 - 315u^8 +
70u^9`` (zero derivatives 1..4 at both ends), so position and velocity, and the derivatives
up to the 4th, never jump.
"""

import math
from math import comb

import numpy as np
from scipy.interpolate import make_interp_spline

from vts_control.core.trajectory import MAX_DERIVATIVE, sine_derivatives

SMOOTHSTEP = np.array([0, 0, 0, 0, 0, 126, -420, 540, -315, 70], dtype=float)


def smoothstep(u):
    """Return s(u) and its u-derivatives 0..4 for u in [0, 1] (clamped outside)."""
    u = min(max(u, 0.0), 1.0)
    out = np.zeros(MAX_DERIVATIVE + 1)
    poly = SMOOTHSTEP
    for k in range(MAX_DERIVATIVE + 1):
        out[k] = np.polyval(poly[::-1], u)
        poly = np.array([i * poly[i] for i in range(1, len(poly))])
    return out


class Hold:
    """Stand still at ``position`` (rad)."""

    def __init__(self, position):
        """Hold ``position``."""
        self.position = float(position)

    def derivatives(self, t):
        """Return (q, 0, 0, 0, 0)."""
        out = np.zeros(MAX_DERIVATIVE + 1)
        out[0] = self.position
        return out


class Braking:
    """
    Bring a moving link to rest with a polynomial over [t0, t0 + duration].

    It starts with the given derivatives (q, qdot, qdd, q3, q4: a polynomial of degree 8)
    and ends at rest (derivatives 1..4 zero), then holds. Used for a bumpless start: the
    first reference equals the measured motion up to the 4th derivative, so eq. (6) gives
    the torque the drive is already applying.
    """

    def __init__(self, start, t0, duration):
        """``start`` = (q, qdot, ...) at ``t0``; at rest after ``duration`` s."""
        given = [float(x) / math.factorial(i) for i, x in enumerate(start)]
        n = len(given)
        self.t0, self.duration = float(t0), float(duration)
        span = self.duration
        degrees = range(n, n + MAX_DERIVATIVE)
        matrix = np.array([[_falling(i, k) * span ** (i - k) for i in degrees]
                           for k in range(1, MAX_DERIVATIVE + 1)])
        rhs = -np.array([sum(_falling(i, k) * given[i] * span ** (i - k)
                             for i in range(k, n)) for k in range(1, MAX_DERIVATIVE + 1)])
        self.coefficients = np.concatenate([given, np.linalg.solve(matrix, rhs)])

    def derivatives(self, t):
        """Return the polynomial's q..q^(4) at ``t`` (at rest after the end)."""
        tau = min(max(t - self.t0, 0.0), self.duration)
        out = np.zeros(MAX_DERIVATIVE + 1)
        for k in range(MAX_DERIVATIVE + 1):
            out[k] = sum(_falling(i, k) * c * tau ** (i - k)
                         for i, c in enumerate(self.coefficients) if i >= k)
        if t - self.t0 > self.duration:
            out[1:] = 0.0
        return out


def _falling(i, k):
    """Return i (i-1) ... (i-k+1), the factor of the k-th derivative of tau^i."""
    result = 1
    for m in range(k):
        result *= i - m
    return result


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
        Return the oscillation matching (q, qdot, qdd, q3) at ``t0``, or None.

        Harmonic motion has q3 = -w^2 qdot and qdd = -w^2 (q - centre).
        """
        q, v, a, j = (float(x) for x in motion[:4])
        if abs(v) < 1e-3 or not j / v < 0.0:
            return None
        omega = math.sqrt(-j / v)
        if not 2.0 * math.pi * 0.05 <= omega <= 2.0 * math.pi * 20.0:
            return None
        centre = q + a / omega ** 2
        return cls(centre, q - centre, v / omega, omega, t0)

    def derivatives(self, t):
        """Return q..q^(4) at ``t``."""
        out = sine_derivatives(self.amplitude, self.omega,
                               self.omega * (t - self.t0) + self.phase)
        out[0] += self.centre
        return out


class Shifted:
    """A multisine (or any piece) started at ``t0``: evaluates the piece at ``t - t0``."""

    def __init__(self, piece, t0):
        """Start ``piece`` at ``t0``."""
        self.piece, self.t0 = piece, float(t0)

    def derivatives(self, t):
        """Evaluate the piece at ``t - t0``."""
        return np.asarray(self.piece.derivatives(t - self.t0)).reshape(MAX_DERIVATIVE + 1)


class Blend:
    """Blend from ``old`` to ``new`` over [t0, t0 + duration] with the smooth step."""

    def __init__(self, old, new, t0, duration):
        """Blend ``old`` into ``new`` starting at ``t0`` over ``duration`` s."""
        self.old, self.new, self.t0, self.duration = old, new, float(t0), float(duration)

    def finished(self, t):
        """Tell whether the blend is over at ``t`` (the new piece alone remains)."""
        return t >= self.t0 + self.duration

    def derivatives(self, t):
        """Leibniz rule: d^k[(1-s) a + s b] = sum_j C(k,j) s^(j) (b - a)^(k-j) + a^(k)."""
        new = self.new.derivatives(t)
        if self.duration <= 0.0 or t >= self.t0 + self.duration:
            return new
        old = self.old.derivatives(t)
        if t <= self.t0:
            return old
        step = smoothstep((t - self.t0) / self.duration)
        step[1:] /= self.duration ** np.arange(1, MAX_DERIVATIVE + 1)
        difference = new - old
        out = old.copy()
        for k in range(MAX_DERIVATIVE + 1):
            out[k] += sum(comb(k, j) * step[j] * difference[k - j] for j in range(k + 1))
        return out


class SplineTrajectory:
    """
    C^4 interpolation of sampled positions: a quintic interpolating spline.

    Degree 5 splines have continuous derivatives up to the 4th. The end conditions are the
    first two derivatives at both ends (the given end velocities, zero accelerations);
    before the first and after the last point the trajectory holds.
    """

    def __init__(self, times, positions, t0, start_velocity=0.0, end_velocity=0.0):
        """Interpolate ``positions`` (rad) at ``times`` (s from ``t0``)."""
        self.t0 = float(t0)
        self.times = np.asarray(times, dtype=float)
        self.spline = make_interp_spline(
            self.times, np.asarray(positions, dtype=float), k=5,
            bc_type=([(1, start_velocity), (2, 0.0)], [(1, end_velocity), (2, 0.0)]))

    def derivatives(self, t):
        """Return q and its derivatives 1..4 at absolute time ``t``."""
        local = min(max(t - self.t0, self.times[0]), self.times[-1])
        out = np.array([float(self.spline(local, nu=k)) for k in range(MAX_DERIVATIVE + 1)])
        if t - self.t0 < self.times[0] or t - self.t0 > self.times[-1]:
            out[1:] = 0.0
        return out

    def sample(self, count=2000):
        """Return (t, derivatives) on a grid over the whole trajectory (for validation)."""
        t = np.linspace(self.times[0], self.times[-1], count)
        return t, np.array([self.spline(t, nu=k) for k in range(MAX_DERIVATIVE + 1)])
