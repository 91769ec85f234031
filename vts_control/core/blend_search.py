"""
The search for a blend's new tone: the exact concentrated least squares over frequency.

Early in a blend the new tone is weak and short, and a peak of the residual's spectrum
misses it by 1-3 Hz (measured): its growing envelope spreads it. Here the gain of adding
the columns ``s cos, s sin`` of one more tone to the blend model
(:mod:`vts_control.core.tone_blend`) is computed for every frequency of a fine grid at
once, from FFTs of the weighted residual and of the weighted basis of the model's span,
and the best frequency starts the blend fit.
"""

import math

import numpy as np

from vts_control.core.tone_blend import blend_shape, BlendProblem, solve_linear


def blend_search(times, values, held, start, ramp, continued, band, new=(), size=4096):
    """
    Find the frequency (Hz) of one more new tone that explains most, for a start and ramp.

    ``new``: new tones already in the model (Hz).

    The exact concentrated least-squares search over a fine frequency grid (the gain of
    adding the columns s cos, s sin to the held-tone model, with the held part projected
    out), evaluated for all frequencies at once with FFTs of the weighted residual and of the
    weighted projection basis (``times`` must be uniform). Return (frequency, gain) or
    (nan, 0) if the band is empty.
    """
    t = np.asarray(times, dtype=float)
    x = np.asarray(values, dtype=float)
    held = [float(f) for f in held]
    problem = BlendProblem(t, x, held, continued)
    theta = np.array([start, ramp] + [float(f) for f in new])
    residual, _, _ = problem.evaluate(theta)
    s = blend_shape(t, start, ramp)
    design = problem.design(theta)
    basis = np.linalg.qr(design)[0]
    size = max(size, 4 * t.size)
    step = (t[-1] - t[0]) / (t.size - 1)
    freqs = np.fft.rfftfreq(size, step)
    half = freqs.size

    def spectrum(weights):
        return np.conj(np.fft.fft(weights, size, axis=0))

    c = spectrum(s * residual)[:half]
    double = spectrum(s * s)
    # Gram matrix of (s cos, s sin), each minus its part in the held model's span
    total = float(np.sum(s * s))
    twice = double[(2 * np.arange(half)) % size]
    gram_cc = 0.5 * (total + twice.real)
    gram_ss = 0.5 * (total - twice.real)
    gram_cs = 0.5 * twice.imag
    e = spectrum(s[:, None] * basis)[:half]
    gram_cc -= np.sum(e.real ** 2, axis=1)
    gram_ss -= np.sum(e.imag ** 2, axis=1)
    gram_cs -= np.sum(e.real * e.imag, axis=1)
    det = gram_cc * gram_ss - gram_cs ** 2
    with np.errstate(divide='ignore', invalid='ignore'):
        gain = (gram_ss * c.real ** 2 - 2.0 * gram_cs * c.real * c.imag
                + gram_cc * c.imag ** 2) / det
    inside = (freqs >= band[0]) & (freqs <= band[1]) & (det > 1e-9 * total ** 2)
    if not np.any(inside):
        return math.nan, 0.0
    gain = np.where(inside, gain, -np.inf)
    i = int(np.argmax(gain))
    return float(freqs[i]), float(gain[i])


def blend_rms(times, values, held, new, start, ramp, continued):
    """RMS residual of the blend model at the given (not fitted) nonlinear parameters."""
    held = [float(f) for f in held]
    frequencies = held + [float(f) for f in new]
    residual = solve_linear(times, values, frequencies, len(held), start, ramp, continued)[0]
    return float(np.sqrt(np.mean(residual ** 2)))
