"""
Flatness feed-forward of the elastic joint: eqs. (5) and (6) with the current stiffness.

The link angle is the flat output. From q_l,d..q_l,d^(4) the spring must deliver
``h = I_l qdd_l,d + G_l(q_l,d) + tau_f,l`` (upper row of (1) with (3)), so the actuator
follows q_a,d = q_l,d + h / K_s (5) and needs tau_a,d = I_a qdd_a,d + h + tau_f,a(qdot_a,d)
(6). The stiffness K_s(t) = G I_t / q_s (11) comes from the measured bearing position; its
rate enters qdot_a,d and qdd_a,d. An additive correction of h and its two rates (the adaptive
harmonic feed-forward of :mod:`vts_control.core.harmonic_feedforward`) keeps the feed-forward
a consistent motion of the model, so the feedback does not fight it.

Plain floats and :mod:`math` throughout: this runs every 1 ms step.
"""

from typing import NamedTuple

from vts_control.core.friction import drive_friction, smooth_sign, smooth_sign_rates
from vts_control.core.inverse_dynamics import link_load_torque

NO_CORRECTION = (0.0, 0.0, 0.0)


class FeedForward(NamedTuple):
    """Desired motion and torque of the drive for one reference point (rad, N*m)."""

    link: tuple              # q_l,d .. q_l,d^(4)
    drive: float             # q_a,d, eq. (5)
    drive_velocity: float
    drive_acceleration: float
    spring_torque: float     # h = K_s (q_a,d - q_l,d)
    friction: float          # tau_f,a(qdot_a,d), eq. (4) with a smoothed sign
    torque: float            # tau_a,d, eq. (6)
    link_friction_sign: float


def feed_forward(link, stiffness, stiffness_rate, model, link_smoothing, drive_smoothing,
                 correction=NO_CORRECTION):
    """
    Return the :class:`FeedForward` of eqs. (5), (6) for the reference stack ``link``.

    ``correction`` = (dh, dh', dh'') is added to the spring torque h the link needs and its
    rates (model error learnt online); ``drive_smoothing`` is the width (rad/s) of the drive
    friction sign, ``link_smoothing`` that of the link friction sign (3) inside h.
    """
    link = tuple(float(x) for x in link)
    sign = smooth_sign(link[1], link_smoothing)
    rates = smooth_sign_rates(link[1], link[2], link[3], link_smoothing)
    h, h_dot, h_ddot = link_load_torque(link, model, sign, rates)
    h, h_dot, h_ddot = h + correction[0], h_dot + correction[1], h_ddot + correction[2]
    inverse = 1.0 / stiffness
    rate = stiffness_rate * inverse
    position = link[0] + h * inverse
    velocity = link[1] + (h_dot - h * rate) * inverse
    acceleration = link[2] + (h_ddot - 2.0 * h_dot * rate) * inverse
    friction = drive_friction(velocity, model, drive_smoothing)
    torque = model.actuator_inertia * acceleration + h + friction
    return FeedForward(link, position, velocity, acceleration, h, friction, torque, sign)
