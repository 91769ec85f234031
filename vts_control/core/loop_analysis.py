"""
Eigen-analysis of the sampled, delayed closed loop: the check behind every gain change.

Each loop is written as one linear map of its state at the sample instants t_k: the plant
(linearised eq. (1), zero-order hold of period h), the controller's own states and the
commands still to take effect (a command computed at t_k acts from t_k + d, held). The
plant's delay may differ from the one the controller assumes (``plant_delay``): the check
asks for stability with the configured delay and with ``delay_margin`` periods more.

- ``observer``: Kalman filter driven by the commands as the controller assumes the plant
  sees them, prediction to t_k + d, state feedback (:mod:`vts_control.core.loop_design`);
- ``classic``: the cascade of :mod:`vts_control.core.classic_control` on the driver's
  velocities (backward differences low-passed at 200 Hz, the encoders' default) and its
  filtered velocity errors;
- ``hold``: the damped hold of :mod:`vts_control.core.damped_hold` on the same velocities.

Reference and feed-forward cancel in error coordinates, so the map is the error dynamics.
"""

import math

import numpy as np

from vts_control.core.loop_design import joint_matrices, observer_matrices, propagation

#: cut-off of the driver's velocity filter the classic law and the hold are checked with
DRIVER_VELOCITY_CUTOFF = 200.0


class Blocks:
    """Named blocks of a loop state plus the buffer of past commands u_(k-1)..u_(k-M)."""

    def __init__(self, sizes, buffer):
        """Lay out the blocks ``sizes`` (name -> length) then ``buffer`` past commands."""
        self.slices, start = {}, 0
        for name, size in sizes.items():
            self.slices[name] = slice(start, start + size)
            start += size
        self.first_lag, self.buffer, self.n = start, buffer, start + buffer

    def get(self, name):
        """Return the selection matrix of a block."""
        out = np.zeros((self.slices[name].stop - self.slices[name].start, self.n))
        out[:, self.slices[name]] = np.eye(out.shape[0])
        return out

    def lag(self, i):
        """Return the row selecting u_(k-i), i >= 1."""
        out = np.zeros(self.n)
        out[self.first_lag + i - 1] = 1.0
        return out

    def inputs(self, gammas):
        """Return sum over lags >= 1 of outer(gammas[lag], u_(k-lag)) as a matrix."""
        return sum(np.outer(gammas[i], self.lag(i)) for i in range(1, self.buffer + 1))

    def transition(self, blocks, command):
        """Assemble the map: each block's next value, the new command, the shifted buffer."""
        rows = [blocks[name] for name in self.slices] + [command[None, :]]
        rows += [self.lag(i)[None, :] for i in range(1, self.buffer)]
        return np.vstack(rows)


def _buffer(period, *delays):
    return max(int(math.ceil(d / period - 1e-9)) for d in delays) + 3


def _plant_step(model, stiffness, period, plant_delay, blocks, command):
    """Return x_(k+1) as a matrix over the loop state, given the row of u_k."""
    a, b = joint_matrices(model, stiffness)
    phi, gammas = propagation(a, b, 0.0, period, plant_delay, period, blocks.buffer)
    return (phi @ blocks.get('x') + np.outer(gammas[0], command)
            + blocks.inputs(gammas))


def observer_loop(model, stiffness, period, delay, feedback, observer_gain, plant_delay=None,
                  plant_model=None):
    """Return the closed-loop map of the observer-based law (see the module docstring)."""
    plant_delay = delay if plant_delay is None else plant_delay
    blocks = Blocks({'x': 4, 'z': 6}, _buffer(period, delay, plant_delay))
    a, b, c = observer_matrices(model, stiffness)
    phi, gammas = propagation(a, b, -period, 0.0, delay, period, blocks.buffer)
    before = phi @ blocks.get('z') + blocks.inputs(gammas)
    gain = np.asarray(observer_gain, dtype=float).reshape(6, 2)
    estimate = (np.eye(6) - gain @ c) @ before + gain @ c[:, :4] @ blocks.get('x')
    phi, gammas = propagation(a, b, 0.0, delay, delay, period, blocks.buffer)
    predicted = phi[:4] @ estimate + blocks.inputs(gammas[:, :4])
    command = -np.asarray(feedback, dtype=float) @ predicted
    x_next = _plant_step(plant_model or model, stiffness, period, plant_delay, blocks, command)
    return blocks.transition({'x': x_next, 'z': estimate}, command)


def _driver_velocities(blocks, period):
    """Return (measured positions, driver velocities) as matrices over the loop state."""
    y = blocks.get('x')[[0, 2]]
    alpha = 1.0 - math.exp(-2.0 * math.pi * DRIVER_VELOCITY_CUTOFF * period)
    v = (1.0 - alpha) * blocks.get('v') + alpha * (y - blocks.get('y')) / period
    return y, v


def classic_loop(model, stiffness, period, delay, law, plant_delay=None):
    """Return the closed-loop map of the classic cascade ``law`` (a ClassicLaw)."""
    plant_delay = delay if plant_delay is None else plant_delay
    blocks = Blocks({'x': 4, 'y': 2, 'v': 2, 'e': 2}, _buffer(period, plant_delay))
    y, v = _driver_velocities(blocks, period)
    alpha = 1.0 - math.exp(-law.rate * period)
    e = (1.0 - alpha) * blocks.get('e') - alpha * v       # filtered velocity errors
    m = model
    link_ref = (m.link_inertia * (law.kd_link * e[0] - law.kp_link * y[0])
                + m.gravity_stiffness * y[0]) / stiffness
    command = (stiffness * (y[1] - y[0]) + law.kp_drive * (y[0] + link_ref - y[1])
               + law.kd_drive * e[1])
    x_next = _plant_step(model, stiffness, period, plant_delay, blocks, command)
    return blocks.transition({'x': x_next, 'y': y, 'v': v, 'e': e}, command)


def hold_loop(model, stiffness, period, delay, hold_gains, plant_delay=None):
    """Return the closed-loop map of the damped hold with ``hold_gains`` (kp, kd, g)."""
    plant_delay = delay if plant_delay is None else plant_delay
    blocks = Blocks({'x': 4, 'y': 2, 'v': 2}, _buffer(period, plant_delay))
    y, v = _driver_velocities(blocks, period)
    kp, kd, g = hold_gains
    command = kp * (-g * v[0] - y[1]) - kd * v[1]
    x_next = _plant_step(model, stiffness, period, plant_delay, blocks, command)
    return blocks.transition({'x': x_next, 'y': y, 'v': v}, command)


def spectral_radius(matrix):
    """Return max |z| over the eigenvalues of a closed-loop map."""
    return float(np.max(np.abs(np.linalg.eigvals(matrix))))


def pole_table(matrix, period, floor=1e-6):
    """
    Return the non-trivial poles as (|z|, Hz, damping), slowest first.

    Poles at the origin (the delay buffer, deadbeat) are left out; s = ln(z) / h gives the
    equivalent continuous frequency |s| / 2 pi and damping -Re(s) / |s|.
    """
    rows = []
    for z in np.linalg.eigvals(matrix):
        if abs(z) < floor or (z.imag < 0.0):
            continue
        s = np.log(complex(z)) / period
        rows.append((float(abs(z)), float(abs(s) / (2.0 * math.pi)),
                     float(-s.real / abs(s)) if abs(s) > 0 else 1.0))
    return sorted(rows, key=lambda r: -r[0])
