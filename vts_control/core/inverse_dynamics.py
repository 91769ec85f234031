"""
Inverse dynamics of the elastic joint: actuator motion (5) and actuator torque (6).

Given the desired link motion q_l,d and its derivatives (k = 0..4), eq. (5) gives

    q_a,d = (I_l qdd_l,d + G_l(q_l,d) + tau_f,l) / K_s + q_l,d

and eq. (6) ``tau_a,d = I_a qdd_a,d + K_s (q_a,d - q_l,d) + tau_f,a(qdot_a,d)``.
With the exact ``sign()`` of eq. (3) the link friction term is piecewise constant: between
link reversals it has zero derivatives, and at each reversal q_a,d steps by
``2 tau_f,l / K_s`` (see :mod:`vts_control.core.energy` for the work of those steps).
Every function broadcasts over its array arguments; :func:`link_load_torque` given a
sequence of plain floats computes with :mod:`math` (the link controller's per-step path).
"""

import math
from typing import NamedTuple

import numpy as np

from vts_control.core.friction import drive_friction


class ActuatorMotion(NamedTuple):
    """Desired actuator angle, velocity, acceleration (rad, rad/s, rad/s^2), eq. (5)."""

    position: np.ndarray
    velocity: np.ndarray
    acceleration: np.ndarray
    spring_torque: np.ndarray


def link_load_torque(link, model, friction_sign=0.0, friction_sign_rates=(0.0, 0.0)):
    """
    Torque the spring must deliver to the link and its first two time derivatives.

    ``h = I_l qdd_l + m_l g l_l sin(q_l) + tau_f,l_hat * friction_sign`` (upper row of (1)
    with (3)); ``link`` is the stack (q, qdot, qdd, q3, q4) with k on the first axis.
    With the exact ``sign()`` the friction sign is piecewise constant between link reversals
    (``friction_sign_rates = (0, 0)``); a smoothed sign passes its two time derivatives
    (:func:`vts_control.core.friction.smooth_sign_rates`).
    """
    q, qd, qdd, q3, q4 = link[0], link[1], link[2], link[3], link[4]
    c = model.gravity_stiffness
    if isinstance(q, float):
        sin, cos = math.sin(q), math.cos(q)
        sign, rate, second = friction_sign, friction_sign_rates[0], friction_sign_rates[1]
    else:
        sin, cos = np.sin(q), np.cos(q)
        sign = np.asarray(friction_sign)
        rate, second = (np.asarray(r) for r in friction_sign_rates)
    tau = model.link_coulomb_friction
    h = model.link_inertia * qdd + c * sin + tau * sign
    h_dot = model.link_inertia * q3 + c * cos * qd + tau * rate
    h_ddot = model.link_inertia * q4 + c * (cos * qdd - sin * qd ** 2) + tau * second
    return h, h_dot, h_ddot


def actuator_motion(link, stiffness, model, friction_sign=0.0, friction_sign_rates=(0.0, 0.0)):
    """Desired actuator motion q_a,d and its derivatives from eq. (5) for constant K_s."""
    h, h_dot, h_ddot = link_load_torque(link, model, friction_sign, friction_sign_rates)
    return ActuatorMotion(position=link[0] + h / stiffness,
                          velocity=link[1] + h_dot / stiffness,
                          acceleration=link[2] + h_ddot / stiffness,
                          spring_torque=h + 0.0 * stiffness)


def actuator_torque(motion, model, with_friction=True, smoothing=0.0):
    """Desired drive torque tau_a,d in N*m at the gear output, eq. (6)."""
    torque = model.actuator_inertia * motion.acceleration + motion.spring_torque
    if with_friction:
        torque = torque + drive_friction(motion.velocity, model, smoothing)
    return torque
