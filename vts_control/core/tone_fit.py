"""
Tones in a window of samples: spectral peaks and the joint least-squares fit.

The model of a window (times t centred on the window, so the fitted frequencies and the
chirp rate are those of the window's centre)::

    x(t) = c + sum_k a_k cos(theta_k) + b_k sin(theta_k),   theta_k = 2 pi (f_k t + beta_k t^2 / 2)

with a chirp rate beta only for the first tone (``chirp=True``), 0 otherwise. For tones in
white noise the least-squares fit is the maximum-likelihood estimate; fitting all tones
jointly removes the leakage bias a windowed FFT peak has between close tones. The
nonlinear parameters (f_k, beta) are found by Gauss-Newton from initial frequencies (the
peaks of the zero-padded Hann spectrum, or the previous estimate), the linear ones (c, a_k,
b_k) by linear least squares at each step. The covariance of the estimate is
``s^2 (J^T J)^-1`` with the residual variance s^2: it attains the Cramer-Rao bound for tones
in white noise, so it is the estimate's own uncertainty.
"""

import math
from typing import NamedTuple

import numpy as np

TWO_PI = 2.0 * math.pi
#: A tone's amplitude must exceed this many standard deviations of its estimate.
SIGNIFICANCE = 5.0
#: A tone's amplitude may differ by this share between the halves of a steady window.
STEADY = 0.1


class ToneFit(NamedTuple):
    """Result of :func:`fit_tones`: per-tone arrays and the chirp of tone 0."""

    frequencies: np.ndarray       # Hz at t = 0 of the times given
    cosine: np.ndarray            # a_k (rad)
    sine: np.ndarray              # b_k (rad)
    offset: float                 # c (rad)
    chirp: float                  # beta of tone 0 (Hz/s), 0 without chirp
    frequency_sigma: np.ndarray   # standard deviation of f_k (Hz)
    chirp_sigma: float            # standard deviation of beta (Hz/s)
    chirp_covariance: float       # covariance of f_0 and beta (Hz^2/s)
    residual: np.ndarray

    @property
    def amplitudes(self):
        """A_k = hypot(a_k, b_k) in rad."""
        return np.hypot(self.cosine, self.sine)


def _phases(times, frequencies, chirp):
    angle = TWO_PI * np.outer(times, frequencies)
    if chirp:
        angle[:, 0] += math.pi * chirp * times ** 2
    return angle


def fit_tones(times, signal, frequencies, band=(0.0, math.inf), chirp=False, iterations=8,
              tolerance=1e-8, max_step=math.inf):
    """
    Jointly fit tones at the initial ``frequencies`` (Hz) to ``signal`` at ``times`` (s).

    Frequencies stay within ``band`` (Hz) and move at most ``max_step`` Hz per Gauss-Newton
    step (a trust region: a poor start does not jump to a far minimum). With ``chirp`` the
    first tone also gets a linear frequency change (its rate is returned as ``chirp``).
    Return a :class:`ToneFit`.
    """
    t = np.asarray(times, dtype=float)
    x = np.asarray(signal, dtype=float)
    f = np.array(frequencies, dtype=float)
    count, beta = f.size, 0.0
    low, high = band
    linear = 1 + 2 * count
    reach = float(np.max(np.abs(t))) or 1.0
    converged = False
    for iteration in range(iterations + 1):
        angle = _phases(t, f, beta)
        columns = [np.ones_like(t), np.cos(angle), np.sin(angle)]
        basis = np.column_stack(columns)
        coefficients = _solve(basis.T @ basis, basis.T @ x, basis, x)
        a, b = coefficients[1:linear - count], coefficients[linear - count:]
        residual = x - basis @ coefficients
        # d x / d f_k = 2 pi t (-a_k sin + b_k cos); d x / d beta = pi t^2 (same for tone 0)
        slope = -a * basis[:, 1 + count:] + b * basis[:, 1:1 + count]
        extra = [TWO_PI * t[:, None] * slope]
        if chirp:
            extra.append((math.pi * t ** 2 * slope[:, 0])[:, None])
        jacobian = np.column_stack([basis] + extra)
        normal = jacobian.T @ jacobian
        if converged or iteration == iterations:
            break
        step = _solve(normal, jacobian.T @ residual, jacobian, residual)[linear:]
        step[:count] = np.clip(step[:count], -max_step, max_step)
        f = np.clip(f + step[:count], low, high)
        if chirp:
            beta += max(-max_step / reach, min(max_step / reach, step[count]))
        converged = bool(np.max(np.abs(step[:count])) < tolerance
                         and (not chirp or abs(step[count]) * reach < tolerance))
    dof = max(1, t.size - jacobian.shape[1])
    variance = float(residual @ residual) / dof
    try:
        covariance = variance * np.linalg.inv(normal)
    except np.linalg.LinAlgError:
        covariance = np.full(normal.shape, math.inf)
    diagonal = np.sqrt(np.abs(np.diag(covariance)))
    return ToneFit(f, a, b, float(coefficients[0]), beta, diagonal[linear:linear + count],
                   float(diagonal[-1]) if chirp else 0.0,
                   float(covariance[linear, -1]) if chirp else 0.0, residual)


def _solve(normal, rhs, matrix, target):
    """Solve the normal equations; fall back to least squares where they are singular."""
    try:
        solution = np.linalg.solve(normal, rhs)
        if np.all(np.isfinite(solution)):
            return solution
    except np.linalg.LinAlgError:
        pass
    return np.linalg.lstsq(matrix, target, rcond=None)[0]


def predict(fit, times):
    """Evaluate a :class:`ToneFit` at ``times`` (s, on the fit's own time base)."""
    t = np.asarray(times, dtype=float)
    angle = _phases(t, fit.frequencies, fit.chirp)
    return fit.offset + np.cos(angle) @ fit.cosine + np.sin(angle) @ fit.sine


def spectral_peaks(signal, rate, band, max_peaks=4, padding=4, floor=0.05, taper=None):
    """
    Frequencies (Hz) of the strongest local maxima of the zero-padded Hann spectrum.

    At most ``max_peaks`` peaks within ``band`` (Hz), strongest first, each at least
    ``floor`` times the strongest (the Hann sidelobes are below 0.03).
    """
    x = np.asarray(signal, dtype=float)
    taper = np.hanning(x.size) if taper is None else taper
    size = padding * x.size
    spectrum = np.abs(np.fft.rfft(taper * (x - np.mean(x)), size))
    freqs = np.fft.rfftfreq(size, 1.0 / rate)
    inside = (freqs >= band[0]) & (freqs <= band[1])
    interior = np.zeros_like(inside)
    interior[1:-1] = (spectrum[1:-1] >= spectrum[:-2]) & (spectrum[1:-1] > spectrum[2:])
    candidates = np.nonzero(inside & interior)[0]
    if candidates.size == 0:
        return np.array([])
    strongest = candidates[np.argsort(spectrum[candidates])[::-1][:max_peaks]]
    return freqs[strongest[spectrum[strongest] >= floor * spectrum[strongest[0]]]]


def strongest_peak(signal, rate, band, padding=4):
    """
    (frequency Hz, amplitude rad) of the strongest peak of the Hann spectrum in ``band``.

    The amplitude is the peak's magnitude scaled by the taper's sum (exact for a tone on a
    bin); (nan, 0) if the band holds no peak.
    """
    x = np.asarray(signal, dtype=float)
    taper = np.hanning(x.size)
    size = padding * x.size
    spectrum = np.abs(np.fft.rfft(taper * (x - np.mean(x)), size))
    freqs = np.fft.rfftfreq(size, 1.0 / rate)
    inside = np.nonzero((freqs >= band[0]) & (freqs <= band[1]))[0]
    if inside.size == 0:
        return math.nan, 0.0
    i = inside[int(np.argmax(spectrum[inside]))]
    return float(freqs[i]), float(2.0 * spectrum[i] / np.sum(taper))


def unsteady(fit, times, values, first, rate, band, steady=STEADY, floor=1e-3):
    """
    Tell whether a window fitted by ``fit`` is not stationary (a change the fit missed).

    Either a tone's amplitude (each carrying at least a fifth of the dominant one, index
    ``first``), refitted on each half of the window at the fitted frequencies, differs by
    more than ``steady`` of it (a blend in from rest, an amplitude change), or the residual
    holds more than ``floor`` of the dominant amplitude with a spectral peak standing out
    of it. Noise does neither: it moves amplitudes by about 1 % at 20 dB and is white.
    Exact data (a planned reference) can be held to far tighter values.
    """
    t, x = np.asarray(times, dtype=float), np.asarray(values, dtype=float)
    amplitudes = fit.amplitudes
    count, half = amplitudes.size, t.size // 2
    halves = []
    for part in (slice(0, half), slice(half, t.size)):
        angle = _phases(t[part], fit.frequencies, fit.chirp)
        basis = np.column_stack([np.ones(angle.shape[0]), np.cos(angle), np.sin(angle)])
        c = np.linalg.lstsq(basis, x[part], rcond=None)[0]
        halves.append(np.hypot(c[1:1 + count], c[1 + count:]))
    strong = amplitudes >= 0.2 * amplitudes[first]
    if np.any(np.abs(halves[1] - halves[0])[strong] > steady * amplitudes[strong]):
        return True
    rms = float(np.std(fit.residual))
    if rms <= floor * float(amplitudes[first]):
        return False
    _, peak = strongest_peak(fit.residual, rate, band)
    return peak > SIGNIFICANCE * rms * math.sqrt(3.0 / fit.residual.size)


def frequency_crb(amplitude, sigma, count, rate):
    """
    Cramer-Rao bound (Hz^2) on the frequency of one tone in white noise.

    ``var(f) >= 12 rate^2 / ((2 pi)^2 SNR N (N^2 - 1))`` with SNR = A^2 / (2 sigma^2) and
    N = ``count`` samples at ``rate`` Hz.
    """
    snr = amplitude ** 2 / (2.0 * sigma ** 2)
    return 12.0 * rate ** 2 / (TWO_PI ** 2 * snr * count * (count ** 2 - 1))
