"""Least-squares harmonic fits of sampled signals (pure numpy): what is not the motion."""

import numpy as np


def harmonic_fit(t, x, fundamental, harmonics=5):
    """
    Fit ``x(t)`` by a constant and ``harmonics`` harmonics of ``fundamental`` (Hz).

    Return the fitted signal. With ``t`` covering whole periods the fit is the signal's
    Fourier series truncated at the given harmonic; the rest is noise, stick-slip and
    everything else that is not the periodic motion.
    """
    t, x = np.asarray(t, dtype=float), np.asarray(x, dtype=float)
    omega = 2.0 * np.pi * fundamental * np.arange(1, harmonics + 1)
    phase = np.outer(t, omega)
    basis = np.column_stack([np.ones_like(t), np.cos(phase), np.sin(phase)])
    coefficients, *_ = np.linalg.lstsq(basis, x, rcond=None)
    return basis @ coefficients


def harmonic_residual(t, x, fundamental, harmonics=5):
    """Return ``x`` minus its :func:`harmonic_fit` (the torque residual of issue 12)."""
    return np.asarray(x, dtype=float) - harmonic_fit(t, x, fundamental, harmonics)
