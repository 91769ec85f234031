"""
Forward dynamics of the elastic joint, eq. (1), with the friction of eqs. (3), (4).

State ``x = (q_l, qdot_l, q_a, qdot_a)`` in rad and rad/s. The stiffness may vary in time:
pass a callable ``stiffness(t)`` or a number. Friction uses ``smooth_sign`` with an explicit
width (rad/s); the simulated hardware (``vts_sim_node``) integrates the exact,
discontinuous friction with a stick-slip-aware scheme instead.
"""

import numpy as np

from vts_control.core.friction import drive_friction, link_friction


def state_derivative(t, state, drive_torque, stiffness, model, smoothing=0.1):
    """
    dx/dt of eq. (1): I_l qdd_l = -G_l - K_s (q_l - q_a) - tau_f,l, I_a qdd_a = ...

    ``drive_torque`` and ``stiffness`` are numbers or callables of time.
    """
    q_l, qd_l, q_a, qd_a = state
    k_s = stiffness(t) if callable(stiffness) else stiffness
    tau_a = drive_torque(t) if callable(drive_torque) else drive_torque
    spring = k_s * (q_a - q_l)
    qdd_l = (spring - model.gravity_stiffness * np.sin(q_l)
             - link_friction(qd_l, model, smoothing)) / model.link_inertia
    qdd_a = (tau_a - spring - drive_friction(qd_a, model, smoothing)) / model.actuator_inertia
    return np.array([qd_l, qdd_l, qd_a, qdd_a], dtype=float)


def rk4_step(t, state, dt, drive_torque, stiffness, model, smoothing=0.1):
    """
    One classical Runge-Kutta step of :func:`state_derivative`.

    Explicit and therefore only stable for dt < ~1.3 * smoothing (s, with smoothing in
    rad/s) with Table 1 friction: use it for references and tests, not for the hardware sim.
    """
    k1 = state_derivative(t, state, drive_torque, stiffness, model, smoothing)
    k2 = state_derivative(t + dt / 2, state + dt / 2 * k1, drive_torque, stiffness, model,
                          smoothing)
    k3 = state_derivative(t + dt / 2, state + dt / 2 * k2, drive_torque, stiffness, model,
                          smoothing)
    k4 = state_derivative(t + dt, state + dt * k3, drive_torque, stiffness, model, smoothing)
    return state + dt / 6.0 * (k1 + 2 * k2 + 2 * k3 + k4)
