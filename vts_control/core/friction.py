"""
Friction models of the link (3) and the drive (4).

The paper's laws use ``sign(v)``. Forward simulation and feed-forward need a smooth version:
:func:`smooth_sign` replaces ``sign(v)`` by ``tanh(v / smoothing)``, where ``smoothing`` (rad/s)
is an explicit parameter; ``smoothing=0`` (the default) gives the exact discontinuous law
used by the energy analysis, which handles the discontinuities analytically instead.

The drive law (4) is the paper's curve fit with sigma < 0 and delta < 0. With delta < 0 the
Stribeck term vanishes at zero speed and grows with speed; with sigma < 0 the total drive
friction turns negative (the model stops being passive) above 46.5 rad/s with Table 1, far
beyond the drive speeds of the paper's motions (under 2 rad/s) — see
:func:`drive_friction_is_passive`.

Every function broadcasts over arrays; given plain Python floats it computes with
:mod:`math` and returns a float (the controllers call them once per 1 ms step, where numpy's
per-call overhead on scalars would dominate).
"""

import math

import numpy as np


def smooth_sign(velocity, smoothing=0.0):
    """``sign(v)`` for ``smoothing == 0``, else ``tanh(v / smoothing)`` (smoothing in rad/s)."""
    if isinstance(velocity, float):
        if smoothing <= 0.0:
            return float((velocity > 0.0) - (velocity < 0.0))
        return math.tanh(velocity / smoothing)
    velocity = np.asarray(velocity, dtype=float)
    if smoothing <= 0.0:
        return np.sign(velocity)
    return np.tanh(velocity / smoothing)


def smooth_sign_rates(velocity, acceleration, jerk, smoothing):
    """
    First and second time derivatives of ``tanh(v / smoothing)`` along a trajectory.

    Eq. (5) with a smoothed link friction sign needs them for qdot_a,d and qdd_a,d.
    """
    if isinstance(velocity, float):
        s = math.tanh(velocity / smoothing)
    else:
        s = np.tanh(np.asarray(velocity, dtype=float) / smoothing)
    sech2 = 1.0 - s ** 2
    rate = sech2 * acceleration / smoothing
    second = sech2 * (jerk / smoothing - 2.0 * s * (acceleration / smoothing) ** 2)
    return rate, second


def link_friction(velocity, model, smoothing=0.0):
    """Link Coulomb friction torque tau_f,l = tau_f,l_hat * sign(qdot_l), eq. (3), in N*m."""
    return model.link_coulomb_friction * smooth_sign(velocity, smoothing)


def stribeck_shape(speed, model):
    """``exp(-|v/V_S|^delta)`` of eq. (4) for ``speed = |v|``, finite at zero for any delta."""
    if isinstance(speed, float):
        power = model.drive_stribeck_form_factor * math.log(
            max(speed, 1e-300) / model.drive_stribeck_velocity)
        return 0.0 if power > 700.0 else math.exp(-math.exp(power))
    speed = np.asarray(speed, dtype=float)
    ratio = np.maximum(speed, 1e-300) / model.drive_stribeck_velocity
    with np.errstate(over='ignore'):
        return np.exp(-np.exp(model.drive_stribeck_form_factor * np.log(ratio)))


def drive_friction(velocity, model, smoothing=0.0):
    """
    Drive friction tau_f,a of eq. (4) in N*m: Coulomb + Stribeck + viscous.

    ``tau = s(v) (tau_coul + (tau_stri - tau_coul) exp(-|v/V_S|^delta)) + sigma v`` with
    ``s = sign`` or its smooth version.
    """
    if not isinstance(velocity, float):
        velocity = np.asarray(velocity, dtype=float)
    level = model.drive_coulomb_friction + (
        model.drive_stribeck_friction - model.drive_coulomb_friction) * stribeck_shape(
            abs(velocity), model)
    return smooth_sign(velocity, smoothing) * level + model.drive_viscous_friction * velocity


def drive_friction_is_passive(velocity, model):
    """Tell where eq. (4) dissipates (tau_f,a * v >= 0); False marks the invalid fit region."""
    velocity = np.asarray(velocity, dtype=float)
    return drive_friction(velocity, model) * velocity >= 0.0
