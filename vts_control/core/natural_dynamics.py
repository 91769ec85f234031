"""
Natural dynamics of the linearised system: eq. (2) and the two natural frequencies.

Linearising G_l(q_l) = m_l g l_l sin(q_l) about q_l = 0 gives ``M qdd + K q = 0`` with
``M = diag(I_l, I_a)`` and ``K = [[K_s + c, -K_s], [-K_s, K_s]]``, ``c = m_l g l_l``.
All frequencies here are angular (rad/s); convert at the user-facing edge.
"""

import numpy as np

from vts_control.core.errors import InfeasibleError


def antiresonance_frequency(stiffness, model):
    """omega_s,a = sqrt((K_s + m_l g l_l) / I_l) in rad/s, eq. (2)."""
    stiffness = np.asarray(stiffness, dtype=float)
    return np.sqrt((stiffness + model.gravity_stiffness) / model.link_inertia)


def min_antiresonance_omega(model):
    """Lowest omega with a positive antiresonance stiffness: sqrt(m_l g l_l / I_l), rad/s."""
    return float(np.sqrt(model.gravity_stiffness / model.link_inertia))


def antiresonance_stiffness(omega, model):
    """
    K_s that puts the antiresonance at ``omega`` (rad/s): I_l omega^2 - m_l g l_l, eq. (2).

    Raises :class:`InfeasibleError` where the result would not be positive, i.e. for
    ``omega <= sqrt(m_l g l_l / I_l)`` (0.807 Hz with Table 1).
    """
    omega = np.asarray(omega, dtype=float)
    stiffness = model.link_inertia * omega ** 2 - model.gravity_stiffness
    if np.any(~(stiffness > 0.0)):
        limit = min_antiresonance_omega(model)
        raise InfeasibleError(
            f'no positive antiresonance stiffness for omega = {np.min(omega):.4g} rad/s '
            f'({np.min(omega) / (2 * np.pi):.4g} Hz): it must exceed {limit:.4g} rad/s '
            f'({limit / (2 * np.pi):.4g} Hz)')
    return stiffness


def natural_frequencies(stiffness, model):
    """
    Both natural frequencies (omega_n1, omega_n2) in rad/s, as arrays shaped like K_s.

    Closed-form roots of ``det(K - omega^2 M) = 0``; they equal the square roots of the
    generalised eigenvalues of (K, M) (tested against ``scipy.linalg.eigh``).
    """
    stiffness = np.asarray(stiffness, dtype=float)
    inertia_l, inertia_a, c = model.link_inertia, model.actuator_inertia, model.gravity_stiffness
    # I_l I_a w^4 - (I_a (K_s + c) + I_l K_s) w^2 + K_s c = 0
    b = inertia_a * (stiffness + c) + inertia_l * stiffness
    product = inertia_l * inertia_a
    discriminant = np.sqrt(b ** 2 - 4.0 * product * stiffness * c)
    w2_high = (b + discriminant) / (2.0 * product)
    w2_low = np.where(w2_high > 0, stiffness * c / (product * np.where(w2_high > 0, w2_high, 1)),
                      0.0)
    return np.sqrt(w2_low), np.sqrt(w2_high)


def stiffness_matrices(stiffness, model):
    """(M, K) of the linearised eq. (1) for one stiffness value."""
    mass = np.diag([model.link_inertia, model.actuator_inertia])
    c = model.gravity_stiffness
    return mass, np.array([[stiffness + c, -stiffness], [-stiffness, stiffness]])


def natural_mode_stiffness(omega, model):
    """
    K_s whose natural frequency equals ``omega`` (rad/s), from det(K - omega^2 M) = 0.

    ``K_s = I_a w^2 (I_l w^2 - c) / ((I_a + I_l) w^2 - c)``. For omega above
    sqrt(c / I_l) this is the second natural mode; below sqrt(c / (I_l + I_a)) the first.
    Between the two no positive stiffness has a natural frequency at omega: NaN is returned.
    """
    omega = np.asarray(omega, dtype=float)
    w2 = omega ** 2
    c = model.gravity_stiffness
    with np.errstate(divide='ignore', invalid='ignore'):
        stiffness = model.actuator_inertia * w2 * (model.link_inertia * w2 - c) / (
            (model.actuator_inertia + model.link_inertia) * w2 - c)
    return np.where(stiffness > 0.0, stiffness, np.nan)
