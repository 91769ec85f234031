"""
A command's blend inside the window: the old tones fade out, the new ones fade in.

The link controller enters every command through ``q = (1 - s) q_old + s q_new`` with the C^4
smooth step ``s(u)``, ``u = (t - t_b) / r`` (:mod:`vts_control.core.reference`; r is the
command's ramp, 0.5-1 s typically). No stationary model of a short window represents that:
both tones are amplitude-modulated across the window and a stationary fit drifts to
frequencies between them (measured: 2.0 -> 1.4 Hz gives 1.5-2.6 Hz mid-blend). The blend
model does::

    x(t) = (1 - s) c_old + s c_new
           + sum_{k held} (1 - s) (a_k cos + b_k sin) + s (a'_k cos + b'_k sin)
           + sum_{j new}  s (a_j cos + b_j sin)

The *held* tones are the old motion's (frequencies known from before the blend, fixed; they
may continue in the new motion with other amplitudes and phases, as when a second sine is
added); the *new* tones are searched. For given (t_b, r, new frequencies) the model is
linear; those are found by Levenberg-Marquardt on the residual (variable projection, a
numerical Jacobian of three or four columns). The fit is exact for one multisine blended
into another, whatever the ramp, and gives the new tones' frequencies from about a third of
the blend on.
"""

import math
from typing import NamedTuple

import numpy as np

from vts_control.core.reference import SMOOTHSTEP, smoothstep, SMOOTHSTEP_SHAPE
from vts_control.core.tone_fit import TWO_PI

#: s(u) and s'(u) coefficients, highest power first (for numpy.polyval).
SLOPE = np.array(SMOOTHSTEP[1][::-1], dtype=float)


def blend_shape(times, start, ramp):
    """Return the smooth step s((t - start) / ramp) of the link controller's blends."""
    return np.polyval(SMOOTHSTEP_SHAPE,
                      np.clip((np.asarray(times, dtype=float) - start) / ramp, 0.0, 1.0))


def takeover_fraction(old, new):
    """
    Return the blend fraction u where the new motion takes over: s A_new = (1 - s) A_old.

    ``old``, ``new``: the dominant amplitudes (rad) of the old and new motion; 0.5 for
    equal amplitudes (s is symmetric), bisected otherwise.
    """
    share = old / (old + new) if old + new > 0.0 else 0.5
    low, high = 0.0, 1.0
    for _ in range(30):
        middle = 0.5 * (low + high)
        if smoothstep(middle)[0] < share:
            low = middle
        else:
            high = middle
    return 0.5 * (low + high)


class BlendFit(NamedTuple):
    """Result of :func:`fit_blend` (frequencies: the held first, then the new)."""

    frequencies: np.ndarray   # Hz
    held: int                 # how many of them are held (old) tones
    old: np.ndarray           # amplitude of each tone in the old motion (rad; 0 for new ones)
    new: np.ndarray           # amplitude of each tone in the new motion (rad)
    start: float              # t_b (s)
    ramp: float               # r (s)
    rms: float                # residual RMS (rad)
    continued: bool           # whether the held tones may go on in the new motion


class BlendProblem:
    """The blend model for one window: design matrix, residual and Jacobian."""

    def __init__(self, times, values, held, continued):
        """Hold the data and the held tones' columns (their frequencies are fixed)."""
        self.t = np.asarray(times, dtype=float)
        self.x = np.asarray(values, dtype=float)
        self.held, self.continued = len(held), continued
        angle = TWO_PI * np.outer(self.t, held)
        self.held_cos, self.held_sin = np.cos(angle), np.sin(angle)

    def design(self, theta):
        """Return the design matrix at theta = (t_b, r, f...) (see :meth:`evaluate`)."""
        return self.evaluate(theta, design_only=True)

    def evaluate(self, theta, jacobian=False, design_only=False):
        """
        Residual, full coefficients and (optionally) the Jacobian at theta = (t_b, r, f...).

        Coefficients: offsets (old, new), the held tones' old cos and sin, then the new
        motion's cos and sin of every tone (the held ones' zero unless ``continued``). The
        Jacobian is Kaufman's variable-projection form ``-P (dD/dtheta) c``.
        """
        t, held = self.t, self.held
        start, ramp, free = theta[0], theta[1], theta[2:]
        u = (t - start) / ramp
        clamped = np.clip(u, 0.0, 1.0)
        s = np.polyval(SMOOTHSTEP_SHAPE, clamped)
        angle = TWO_PI * np.outer(t, free)
        cos = np.concatenate([self.held_cos, np.cos(angle)], axis=1)
        sin = np.concatenate([self.held_sin, np.sin(angle)], axis=1)
        total = cos.shape[1]
        first = 0 if self.continued else held
        grown = total - first
        design = np.empty((t.size, 2 + 2 * held + 2 * grown))
        design[:, 0], design[:, 1] = 1.0 - s, s
        design[:, 2:2 + held] = design[:, :1] * self.held_cos
        design[:, 2 + held:2 + 2 * held] = design[:, :1] * self.held_sin
        design[:, 2 + 2 * held:2 + 2 * held + grown] = design[:, 1:2] * cos[:, first:]
        design[:, 2 + 2 * held + grown:] = design[:, 1:2] * sin[:, first:]
        if design_only:
            return design
        if jacobian:
            q, upper = np.linalg.qr(design)
            solution = np.linalg.lstsq(upper, q.T @ self.x, rcond=None)[0]
        else:
            solution = np.linalg.lstsq(design, self.x, rcond=None)[0]
        residual = self.x - design @ solution
        c = np.zeros(2 + 2 * held + 2 * total)
        c[:2 + 2 * held] = solution[:2 + 2 * held]
        rest = solution[2 + 2 * held:]
        c[2 + 2 * held + first:2 + 2 * held + total] = rest[:grown]
        c[2 + 2 * held + total + first:] = rest[grown:]
        if not jacobian:
            return residual, c, None
        old_c, old_s = c[2:2 + held], c[2 + held:2 + 2 * held]
        new_c, new_s = c[2 + 2 * held:2 + 2 * held + total], c[2 + 2 * held + total:]
        # d(design c)/ds, then ds/dt_b = -s'(u) / r and ds/dr = -s'(u) u / r
        along = (c[1] - c[0] + cos[:, :held] @ -old_c + sin[:, :held] @ -old_s
                 + cos @ new_c + sin @ new_s)
        slope = np.where((u > 0.0) & (u < 1.0), np.polyval(SLOPE, clamped), 0.0)
        columns = [-slope / ramp * along, -slope * u / ramp * along]
        for j in range(held, total):
            columns.append(s * TWO_PI * t * (-new_c[j] * sin[:, j] + new_s[j] * cos[:, j]))
        derivative = np.column_stack(columns)
        projected = derivative - q @ (q.T @ derivative)
        return residual, c, -projected


def solve_linear(times, values, frequencies, held, start, ramp, continued=True):
    """Linear part only: (residual, coefficients) for fixed nonlinear parameters."""
    problem = BlendProblem(times, values, list(frequencies[:held]), continued)
    return problem.evaluate(np.array([start, ramp] + list(frequencies[held:]), dtype=float))[:2]


def fit_blend(times, values, held, new, start, ramp, ramp_range=(0.2, 2.0),
              band=(0.0, math.inf), continued=True, iterations=12):
    """
    Fit the blend model to ``values`` at ``times`` (s).

    ``held``: frequencies (Hz) of the old tones (fixed); ``new``: initial frequencies of the
    new tones; ``start``, ``ramp``: initial t_b and r (s), r kept in ``ramp_range``, new
    frequencies in ``band``. ``continued``: the held tones may go on in the new motion
    (a tone added to a running one); without, the old motion simply stops (fewer unknowns,
    better conditioned for close tones). Return a :class:`BlendFit`.
    """
    held = [float(f) for f in held]
    count = len(held)
    problem = BlendProblem(times, values, held, continued)

    def clamp(p):
        p[1] = min(max(p[1], ramp_range[0]), ramp_range[1])
        p[2:] = np.clip(p[2:], band[0], band[1])
        return p

    theta = clamp(np.array([start, ramp] + [float(f) for f in new]))
    r, c, jacobian = problem.evaluate(theta, jacobian=True)
    cost, damping = float(r @ r), 1e-3
    exact = 1e-20 * float(problem.x @ problem.x)
    for _ in range(iterations if cost > exact else 0):
        normal, gradient = jacobian.T @ jacobian, jacobian.T @ r
        scale = np.diag(np.diag(normal)) + 1e-18 * np.eye(theta.size)
        improved, tries = False, 0
        while damping < 1e8 and tries < 6:
            tries += 1
            step = -np.linalg.solve(normal + damping * scale, gradient)
            trial = clamp(theta + step)
            r_trial, c_trial, _ = problem.evaluate(trial)
            cost_trial = float(r_trial @ r_trial)
            if cost_trial < cost:
                # converged: the step is below 1 us / 1 uHz, or the fit is exact to 1e-9
                done = np.max(np.abs(step)) < 1e-6 or cost_trial <= exact
                theta, r, c, cost = trial, r_trial, c_trial, cost_trial
                damping, improved = max(damping / 10.0, 1e-9), True
                break
            damping *= 10.0
        if not improved or done:
            break
        r, c, jacobian = problem.evaluate(theta, jacobian=True)
    frequencies = np.array(held + list(theta[2:]))
    total = frequencies.size
    old = np.zeros(total)
    old[:count] = np.hypot(c[2:2 + count], c[2 + count:2 + 2 * count])
    first = 2 + 2 * count
    new_amplitudes = np.hypot(c[first:first + total], c[first + total:first + 2 * total])
    return BlendFit(frequencies, count, old, new_amplitudes, float(theta[0]), float(theta[1]),
                    math.sqrt(cost / problem.t.size), continued)
