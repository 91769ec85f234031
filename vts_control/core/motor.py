"""
DC motor model: current (8), voltage (9) and electrical power for eq. (10).

Torques and speeds are on the gear output (link side of the gearbox); the motor turns
``i_G`` times faster and delivers ``1/i_G`` of the torque.
"""

import numpy as np


def motor_current(torque, model):
    """I = tau_a / (i_G k_t) in A, eq. (8)."""
    return np.asarray(torque, dtype=float) / (model.gear_ratio * model.torque_constant)


def motor_voltage(current, velocity, model, current_rate=0.0):
    """U = L dI/dt + R I + k_b i_G qdot_a in V, eq. (9); pass ``current_rate=0`` to drop L."""
    return (model.inductance * np.asarray(current_rate, dtype=float)
            + model.resistance * np.asarray(current, dtype=float)
            + model.back_emf_constant * model.gear_ratio * np.asarray(velocity, dtype=float))


def electrical_power(torque, velocity, model, torque_rate=None):
    """
    P_el = U I in W for a gear-output torque and speed, eqs. (8)-(10).

    ``torque_rate`` (N*m/s) adds the inductive term L dI/dt * I; ``None`` neglects the
    inductance as the paper does.
    """
    current = motor_current(torque, model)
    current_rate = 0.0 if torque_rate is None else motor_current(torque_rate, model)
    return motor_voltage(current, velocity, model, current_rate) * current
