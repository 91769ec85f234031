"""
The link reference the controller tracks: trajectories, smooth blends and holds.

(The pieces a start enters by, out of a measured motion, are
:mod:`vts_control.core.entry_pieces`.)

Every piece returns q_l,d and its derivatives 0..4 (eq. (5) feeds eq. (6)) at one time as a
tuple of floats, computed in plain Python: the link controller evaluates it every 1 ms
step, where numpy's per-call overhead on five numbers would cost more than the maths. A new
command
blends in over a ramp with the smooth step ``s(u) = 126u^5 - 420u^6 + 540u^7 - 315u^8 +
70u^9`` (zero derivatives 1..4 at both ends), so position and velocity, and the derivatives
up to the 4th, never jump.
"""

import bisect
import copy
from math import comb

import numpy as np
from scipy.interpolate import make_interp_spline, PPoly

from vts_control.core.trajectory import MAX_DERIVATIVE

ORDERS = range(MAX_DERIVATIVE + 1)
BINOMIAL = tuple(tuple(comb(k, j) for j in range(k + 1)) for k in ORDERS)


def falling(i, k):
    """Return i (i-1) ... (i-k+1), the factor of the k-th derivative of tau^i."""
    result = 1
    for m in range(k):
        result *= i - m
    return result


def derivative_coefficients(coefficients):
    """
    Coefficient lists (ascending powers) of a polynomial and its derivatives 1..4.

    ``coefficients[i]`` multiplies tau^i; entry k of the result holds
    ``falling(i, k) * coefficients[i]`` for i >= k, the k-th derivative.
    """
    return tuple(tuple(falling(i, k) * float(c) for i, c in enumerate(coefficients) if i >= k)
                 for k in ORDERS)


def evaluate(stack, tau):
    """Evaluate each polynomial of a :func:`derivative_coefficients` stack at ``tau`` (Horner)."""
    out = []
    for coefficients in stack:
        value = 0.0
        for c in reversed(coefficients):
            value = value * tau + c
        out.append(value)
    return out


# s(u) = 126u^5 - 420u^6 + 540u^7 - 315u^8 + 70u^9 and its derivatives
SMOOTHSTEP = derivative_coefficients((0, 0, 0, 0, 0, 126, -420, 540, -315, 70))


#: s(u) as numpy coefficients (descending powers, for np.polyval)
SMOOTHSTEP_SHAPE = np.array(SMOOTHSTEP[0][::-1], dtype=float)


def smoothstep(u):
    """Return s(u) and its u-derivatives 0..4 for u in [0, 1] (clamped outside)."""
    return evaluate(SMOOTHSTEP, min(max(u, 0.0), 1.0))


def positions(piece, times):
    """
    Return q_l,d of ``piece`` at each of ``times`` (array), vectorised where the piece is.

    For the planned points of the preview (hundreds per message, off the 1 kHz path, but in
    a composed graph on its GIL): a piece without its own ``positions`` is evaluated point
    by point.
    """
    times = np.asarray(times, dtype=float)
    if hasattr(piece, 'positions'):
        return piece.positions(times)
    return np.array([piece.derivatives(float(t))[0] for t in times])


class Hold:
    """Stand still at ``position`` (rad)."""

    def __init__(self, position):
        """Hold ``position``."""
        self.position = float(position)

    def derivatives(self, t):
        """Return (q, 0, 0, 0, 0)."""
        return (self.position, 0.0, 0.0, 0.0, 0.0)

    def positions(self, times):
        """Return q at each of ``times`` (see :func:`positions`)."""
        return np.full(np.shape(times), self.position)


class Shifted:
    """A multisine started at ``t0``: evaluates it at ``t - t0``."""

    def __init__(self, piece, t0):
        """Start the multisine ``piece`` at ``t0``."""
        self.piece, self.t0 = piece, float(t0)

    def derivatives(self, t):
        """Evaluate the multisine at ``t - t0``."""
        return self.piece.at(t - self.t0)

    def positions(self, times):
        """Return q at each of ``times`` (see :func:`positions`)."""
        return self.piece.derivatives(times - self.t0, order=0)[0]


class Blend:
    """Blend from ``old`` to ``new`` over [t0, t0 + duration] with the smooth step."""

    def __init__(self, old, new, t0, duration):
        """Blend ``old`` into ``new`` starting at ``t0`` over ``duration`` s."""
        self.old, self.new, self.t0, self.duration = old, new, float(t0), float(duration)

    def finished(self, t):
        """Tell whether the blend is over at ``t`` (the new piece alone remains)."""
        return t >= self.t0 + self.duration

    def positions(self, times):
        """Return q at each of ``times``: (1 - s) old + s new (see :func:`positions`)."""
        old, new = positions(self.old, times), positions(self.new, times)
        u = np.clip((times - self.t0) / self.duration, 0.0, 1.0) if self.duration > 0 else (
            (times >= self.t0).astype(float))
        return old + np.polyval(SMOOTHSTEP_SHAPE, u) * (new - old)

    def derivatives(self, t):
        """Leibniz rule: d^k[(1-s) a + s b] = sum_j C(k,j) s^(j) (b - a)^(k-j) + a^(k)."""
        if t >= self.t0 + self.duration:
            return self.new.derivatives(t)
        old = self.old.derivatives(t)
        if t <= self.t0:                      # (a blend of no duration switches at t0)
            return old
        new = self.new.derivatives(t)
        step = smoothstep((t - self.t0) / self.duration)
        rate = 1.0 / self.duration
        step = [s * rate ** k for k, s in enumerate(step)]      # d^k s / dt^k
        difference = [b - a for a, b in zip(old, new)]
        return tuple(old[k] + sum(BINOMIAL[k][j] * step[j] * difference[k - j]
                                  for j in range(k + 1)) for k in ORDERS)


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
        # per interval i: the local polynomial in (t - x_i), ascending powers; its derivative
        # stack is built when the trajectory reaches it (the arrays travel between
        # processes as two buffers)
        pieces = PPoly.from_spline(self.spline)
        self.breaks = np.ascontiguousarray(pieces.x, dtype=float)
        self.coefficients = np.ascontiguousarray(pieces.c[::-1].T, dtype=float)
        self.cached = (-1, None)

    def started_at(self, t0):
        """Return this spline started at absolute time ``t0`` (shares the coefficients)."""
        other = copy.copy(self)
        other.t0 = float(t0)
        return other

    def derivatives(self, t):
        """Return q and its derivatives 1..4 at absolute time ``t`` (holds outside)."""
        local = t - self.t0
        first, last = float(self.times[0]), float(self.times[-1])
        clamped = min(max(local, first), last)
        breaks = self.breaks
        i = min(max(bisect.bisect_right(breaks, clamped) - 1, 0), len(self.coefficients) - 1)
        while i > 0 and breaks[i] == breaks[i + 1]:    # skip empty intervals
            i -= 1
        index, stack = self.cached
        if index != i:
            stack = derivative_coefficients(self.coefficients[i].tolist())
            self.cached = (i, stack)
        out = evaluate(stack, clamped - float(breaks[i]))
        if local < first or local > last:
            return (out[0], 0.0, 0.0, 0.0, 0.0)
        return tuple(out)

    def positions(self, times):
        """Return q at each of ``times`` (held outside; see :func:`positions`)."""
        local = np.clip(times - self.t0, self.times[0], self.times[-1])
        return self.spline(local)

    def sample(self, count=2000):
        """Return (t, derivatives) on a grid over the whole trajectory (for validation)."""
        t = np.linspace(self.times[0], self.times[-1], count)
        return t, np.array([self.spline(t, nu=k) for k in range(MAX_DERIVATIVE + 1)])
