"""
Design of the observer-based link controller on the sampled, delayed elastic joint.

The linearised eq. (1) about rest, state x = (q_l, qdot_l, q_a, qdot_a):

    I_l qdd_l = K_s (q_a - q_l) - m_l g l_l q_l + d_l,   I_a qdd_a = tau - K_s (q_a - q_l) + d_a

with a link and a drive torque disturbance d_l, d_a (model error, friction (3), (4)) as
random walks for the observer. For one stiffness this module gives

- the state feedback placed on the zero-order-hold model of period h: two pole pairs
  (link and drive bandwidth and damping) at z = exp(s h); the controller applies it to the
  state *predicted* to when its command acts, which places the delayed loop's poles at the
  same points plus the delay's poles at the origin;
- the steady-state Kalman filter (current-estimator form) of the augmented model, measuring
  both encoders (noise = step^2 / 12), driven by the commands as the plant sees them.

:func:`design_schedule` tabulates both over the stiffness range (gain scheduling with K_s,
interpolated per step in log K_s). numpy/scipy, design time only.
"""

import math
from typing import NamedTuple, Tuple

import numpy as np
from scipy.linalg import solve_discrete_are
from scipy.signal import place_poles

from vts_control.core.rod import stiffness_range

#: the schedule spans the rod's range widened by this factor on both ends
SCHEDULE_WIDENING = 1.25
SCHEDULE_POINTS = 17


def joint_matrices(model, stiffness):
    """Return (A, B) of the linearised eq. (1), state (q_l, qdot_l, q_a, qdot_a), input tau."""
    i_l, i_a, c = model.link_inertia, model.actuator_inertia, model.gravity_stiffness
    a = np.array([[0.0, 1.0, 0.0, 0.0],
                  [-(stiffness + c) / i_l, 0.0, stiffness / i_l, 0.0],
                  [0.0, 0.0, 0.0, 1.0],
                  [stiffness / i_a, 0.0, -stiffness / i_a, 0.0]])
    return a, np.array([0.0, 0.0, 0.0, 1.0 / i_a])


def observer_matrices(model, stiffness):
    """Return (A, B, C) of eq. (1) augmented with the disturbances (d_l, d_a): six states."""
    a, b = joint_matrices(model, stiffness)
    big = np.zeros((6, 6))
    big[:4, :4] = a
    big[1, 4] = 1.0 / model.link_inertia
    big[3, 5] = 1.0 / model.actuator_inertia
    c = np.zeros((2, 6))
    c[0, 0] = c[1, 2] = 1.0
    return big, np.concatenate([b, [0.0, 0.0]]), c


def zoh(a, b, duration):
    """
    Return (exp(A T), integral_0^T exp(A s) ds B): the zero-order hold over T s.

    Scaling and squaring of a 12-term Taylor series of the block matrix: these matrices
    are small and their norm times T is below ~10, where this is exact to rounding and
    ~50x faster than :func:`scipy.linalg.expm` on 7 x 7.
    """
    n = a.shape[0]
    block = np.zeros((n + 1, n + 1))
    block[:n, :n], block[:n, n] = a, b
    block *= duration
    squarings = max(0, int(math.ceil(math.log2(max(np.abs(block).sum(axis=1).max(), 1e-300)
                                               / 0.25))))
    block /= 2.0 ** squarings
    e, term = np.eye(n + 1), np.eye(n + 1)
    for i in range(1, 13):
        term = term @ block / i
        e = e + term
    for _ in range(squarings):
        e = e @ e
    return e[:n, :n], e[:n, n]


def command_segments(start, end, delay, period):
    """
    Split [t_k + start, t_k + end] into the runs of one held command each.

    Command j (computed at t_(k-lag)) acts on [t_k - lag h + d, t_k - (lag-1) h + d); return
    ``[(lag, length), ...]`` in time order. ``lag`` 0 is the command computed at t_k.
    """
    out, t = [], start
    while t < end - 1e-12 * period:
        lag = math.ceil((delay - t) / period - 1e-9)       # the command in force at t
        stop = min(end, delay - (lag - 1) * period)
        out.append((lag, stop - t))
        t = stop
    return out


def propagation(a, b, start, end, delay, period, lags):
    """
    Return (Phi, {lag: Gamma}) of x(t_k + end) = Phi x(t_k + start) + sum Gamma u_(k-lag).

    ``lags`` is the length of the command buffer (lags beyond it are not expected).
    """
    n = a.shape[0]
    phi, gammas = np.eye(n), np.zeros((lags + 1, n))
    for lag, length in command_segments(start, end, delay, period):
        step, gamma = zoh(a, b, length)
        phi, gammas = step @ phi, gammas @ step.T
        gammas[lag] += gamma
    return phi, gammas


def pole_pair(bandwidth, damping, period):
    """Return the z-plane pole pair of s^2 + 2 zeta w s + w^2 (w = 2 pi bandwidth)."""
    w = 2.0 * math.pi * bandwidth
    root = np.sqrt(complex(damping ** 2 - 1.0))
    return list(np.exp((-damping * w + np.array([w * root, -w * root])) * period))


def state_feedback(model, stiffness, gains):
    """Return the feedback row k: tau = tau_d - k (x - x_d), placed on the ZOH model."""
    a, b = joint_matrices(model, stiffness)
    phi, gamma = zoh(a, b, gains.sample_period)
    poles = pole_pair(gains.link_bandwidth, gains.link_damping, gains.sample_period) + (
        pole_pair(gains.drive_bandwidth, gains.drive_damping, gains.sample_period))
    poles = np.array(poles)
    for i in range(len(poles)):          # place_poles wants distinct poles: nudge repeats
        while np.any(np.abs(poles[:i] - poles[i]) < 1e-9):
            poles[i] = poles[i] * (1.0 - 1e-6 * (i + 1))
    return place_poles(phi, gamma[:, None], poles).gain_matrix[0]


def kalman_gain(model, stiffness, gains):
    """
    Return the 6 x 2 Kalman gain L (current-estimator form) of the augmented model.

    Process noise: white torque noise on the drive (``observer_torque_noise``) and a tenth
    of it on the link; random walks of d_a (``observer_disturbance_rate``) and of d_l (a
    hundredth). Measurement noise: the encoder steps, uniform rounding, step^2 / 12.
    """
    h = gains.sample_period
    a, _, c = observer_matrices(model, stiffness)
    phi, _ = zoh(a, np.zeros(6), h)
    g = np.zeros((6, 4))
    g[1, 0], g[3, 1] = 1.0 / model.link_inertia, 1.0 / model.actuator_inertia
    g[4, 2] = g[5, 3] = 1.0
    noise = gains.observer_torque_noise ** 2
    rate = gains.observer_disturbance_rate ** 2
    q = g @ np.diag([noise / 100.0, noise, rate / 1e4, rate]) @ g.T * h
    r = np.diag([gains.link_resolution ** 2, gains.drive_resolution ** 2]) / 12.0
    p = solve_discrete_are(phi.T, c.T, q, r)
    return p @ c.T @ np.linalg.inv(c @ p @ c.T + r)


class Schedule(NamedTuple):
    """Gains tabulated over log K_s: feedback rows (4) and Kalman gains (6 x 2, row-major)."""

    log_stiffness: Tuple[float, ...]
    feedback: Tuple[Tuple[float, ...], ...]
    observer: Tuple[Tuple[float, ...], ...]

    def at(self, stiffness):
        """Return (feedback, observer gain) interpolated linearly in log K_s (plain floats)."""
        x, grid = math.log(stiffness), self.log_stiffness
        last = len(grid) - 1
        step = (grid[last] - grid[0]) / last
        i = min(max(int((x - grid[0]) / step), 0), last - 1)
        w = min(max((x - grid[i]) / step, 0.0), 1.0)
        f0, f1, o0, o1 = self.feedback[i], self.feedback[i + 1], self.observer[i], \
            self.observer[i + 1]
        return ([p + w * (q - p) for p, q in zip(f0, f1)],
                [p + w * (q - p) for p, q in zip(o0, o1)])


def design_schedule(model, rod, gains, points=SCHEDULE_POINTS):
    """Tabulate :func:`state_feedback` and :func:`kalman_gain` over the (widened) rod range."""
    low, high = stiffness_range(rod)
    grid = np.linspace(math.log(low / SCHEDULE_WIDENING), math.log(high * SCHEDULE_WIDENING),
                       points)
    feedback, observer = [], []
    for stiffness in np.exp(grid):
        feedback.append(tuple(float(v) for v in state_feedback(model, stiffness, gains)))
        observer.append(tuple(float(v) for v in kalman_gain(model, stiffness, gains).ravel()))
    return Schedule(tuple(float(v) for v in grid), tuple(feedback), tuple(observer))
