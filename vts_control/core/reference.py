"""
The link reference the controller tracks: trajectories, smooth blends and holds.

Every piece returns q_l,d and its derivatives 0..4 (eq. (5) feeds eq. (6)). A new command
blends in over a ramp with the smooth step ``s(u) = 126u^5 - 420u^6 + 540u^7 - 315u^8 +
70u^9`` (zero derivatives 1..4 at both ends), so position and velocity, and the derivatives
up to the 4th, never jump.
"""

from math import comb

import numpy as np
from scipy.interpolate import make_interp_spline

from vts_control.core.trajectory import MAX_DERIVATIVE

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


class Ramp:
    """Constant velocity from ``position`` at ``t0`` (a moving start, for bumpless restart)."""

    def __init__(self, position, velocity, t0):
        """Move at ``velocity`` (rad/s) through ``position`` (rad) at time ``t0`` (s)."""
        self.position, self.velocity, self.t0 = float(position), float(velocity), float(t0)

    def derivatives(self, t):
        """Return (q0 + v (t - t0), v, 0, 0, 0)."""
        out = np.zeros(MAX_DERIVATIVE + 1)
        out[0] = self.position + self.velocity * (t - self.t0)
        out[1] = self.velocity
        return out


class Shifted:
    """A multisine (or any piece) started at ``t0``: evaluates the piece at ``t - t0``."""

    def __init__(self, piece, t0, end=None):
        """Start ``piece`` at ``t0``; after ``end`` (s, absolute) evaluate it at ``end``."""
        self.piece, self.t0, self.end = piece, float(t0), end

    def derivatives(self, t):
        """Evaluate the piece at ``t - t0`` (frozen at rest after ``end``)."""
        if self.end is not None and t > self.end:
            out = np.zeros(MAX_DERIVATIVE + 1)
            out[0] = np.asarray(self.piece.derivatives(self.end - self.t0)).reshape(-1)[0]
            return out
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

    @property
    def end(self):
        """Absolute time of the last point."""
        return self.t0 + float(self.times[-1])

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
