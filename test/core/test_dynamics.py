"""Eq. (1): the inverse-dynamics torque fed forward reproduces the trajectory."""

import math

import numpy as np

from vts_control.core.dynamics import rk4_step, state_derivative
from vts_control.core.friction import smooth_sign, smooth_sign_rates
from vts_control.core.inverse_dynamics import actuator_motion, actuator_torque
from vts_control.core.parameters import ModelParameters
from vts_control.core.trajectory import Multisine, SineComponent

MODEL = ModelParameters()
SMOOTHING = 0.05   # rad/s, the same in the inverse and the forward model


def _feed_forward(trajectory, stiffness):
    def desired(t):
        link = trajectory.derivatives(t)
        sign = smooth_sign(link[1], SMOOTHING)
        rates = smooth_sign_rates(link[1], link[2], link[3], SMOOTHING)
        return link, actuator_motion(link, stiffness, MODEL, sign, rates)

    def torque(t):
        _, motion = desired(t)
        return float(actuator_torque(motion, MODEL, smoothing=SMOOTHING)[0])
    return desired, torque


def test_inverse_dynamics_torque_reproduces_the_trajectory():
    trajectory = Multisine((SineComponent(math.radians(10), 1.6, 0.4),
                            SineComponent(math.radians(5), 0.8, 1.0)))
    stiffness = 70.8
    desired, torque = _feed_forward(trajectory, stiffness)
    link, motion = desired(0.0)
    state = np.array([link[0, 0], link[1, 0], motion.position[0], motion.velocity[0]])
    dt, t, worst = 1e-4, 0.0, 0.0
    while t < 0.5:
        state = rk4_step(t, state, dt, torque, stiffness, MODEL, SMOOTHING)
        t += dt
        link, motion = desired(t)
        worst = max(worst, abs(state[0] - link[0, 0]), abs(state[2] - motion.position[0]))
    assert math.degrees(worst) < 0.01


def test_time_varying_stiffness_is_used():
    state = np.array([0.1, 0.0, 0.0, 0.0])
    soft = state_derivative(0.0, state, 0.0, lambda t: 10.0, MODEL)
    stiff = state_derivative(0.0, state, 0.0, lambda t: 100.0, MODEL)
    assert stiff[1] < soft[1] < 0.0
    assert stiff[3] > soft[3] > 0.0
