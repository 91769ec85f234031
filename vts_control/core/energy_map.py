"""
Energy per oscillation over a (K_s, f_d) grid for a sine q_l,d = A sin(2 pi f_d t).

The paper's Figures 2-3. Vectorised over the grid with numpy; the result equals
:func:`vts_control.core.energy.energy_per_oscillation` point by point (tested).

A zero-offset sine is half-wave antisymmetric and every term of eqs. (1)-(6) is odd, so the
power repeats every half period: the energy is twice the energy from one reversal to the
next (smooth part on a midpoint grid plus the closed-form step at the reversal).
"""

from dataclasses import dataclass, field
import math
from typing import Dict

import numpy as np
from scipy.optimize import brentq

from vts_control.core.energy import (
    check_convention, drive_demand, drive_power, LOSS_CASES, reduce_power, step_energy)
from vts_control.core.errors import ParameterError
from vts_control.core.friction import drive_friction
from vts_control.core.natural_dynamics import (
    antiresonance_stiffness, min_antiresonance_omega, natural_mode_stiffness)
from vts_control.core.trajectory import sine_derivatives

#: Elements per vectorised block; bounds the working memory (~8 arrays of this size).
BLOCK_ELEMENTS = 1 << 20


@dataclass
class EnergyMap:
    """Energy per oscillation (J) per case on the grid ``frequency`` (Hz) x ``stiffness``."""

    stiffness: np.ndarray
    frequency: np.ndarray
    amplitude: float
    convention: str
    energy: Dict[str, np.ndarray] = field(default_factory=dict)
    max_actuator_speed: np.ndarray = None
    friction_fit_speed_limit: float = math.inf

    @property
    def nonpassive(self):
        """Grid points where the drive speed leaves the range where eq. (4) is passive."""
        return self.max_actuator_speed > self.friction_fit_speed_limit


def friction_fit_speed_limit(model):
    """
    Speed (rad/s) above which the fitted drive friction (4) stops being passive.

    With sigma < 0 the slope d tau_f,a / d v turns negative (negative incremental damping,
    the drive friction feeds energy into small speed variations) above this speed — about
    10 rad/s with Table 1; the total friction itself turns negative near 46 rad/s. Map
    points whose drive speed exceeds the limit are flagged (``EnergyMap.nonpassive``).
    """
    grid = np.geomspace(1e-2, 1e4, 4000)
    slope = np.gradient(drive_friction(grid, model), grid)
    negative = np.nonzero(slope < 0.0)[0]
    if negative.size == 0:
        return math.inf
    i = int(negative[0])
    if i == 0:
        return float(grid[0])

    def slope_at(speed):
        step = 1e-6 * speed
        return float(drive_friction(speed + step, model) - drive_friction(speed - step, model))
    return brentq(slope_at, grid[i - 1], grid[i])


def check_grid(name, values, unit):
    """Validate a 1-D ascending grid of positive finite values."""
    values = np.atleast_1d(np.asarray(values, dtype=float))
    if values.ndim != 1 or values.size == 0:
        raise ParameterError(name, values.tolist(), 'must be a non-empty 1-D range')
    if not np.all(np.isfinite(values)):
        raise ParameterError(name, values.tolist(), 'must be finite')
    if np.any(values <= 0.0):
        raise ParameterError(name, float(values.min()), f'must be > 0 {unit}')
    if np.any(np.diff(values) <= 0.0):
        raise ParameterError(name, values.tolist()[:3], 'must be strictly increasing')
    return values


def compute_energy_map(model, stiffness, frequency, amplitude, cases=tuple(LOSS_CASES),
                       convention='abs', samples=128, progress=None):
    """
    Energy per oscillation (J) for every (f_d, K_s) and each loss case.

    ``stiffness`` in N*m/rad, ``frequency`` in Hz, ``amplitude`` in rad; ``samples`` midpoints
    per half period; ``progress(done, total)`` is called after each block.
    """
    stiffness = check_grid('stiffness', stiffness, 'N*m/rad')
    frequency = check_grid('frequency', frequency, 'Hz')
    if not (math.isfinite(amplitude) and amplitude > 0.0):
        raise ParameterError('amplitude', amplitude, 'must be finite and > 0 rad')
    check_convention(convention)
    selected = [LOSS_CASES[name] for name in cases]
    result = EnergyMap(stiffness, frequency, amplitude, convention,
                       {c.name: np.empty((frequency.size, stiffness.size)) for c in selected},
                       np.zeros((frequency.size, stiffness.size)), friction_fit_speed_limit(model))
    fraction = (np.arange(samples) + 0.5) / samples - 0.5
    rows = max(1, BLOCK_ELEMENTS // (stiffness.size * samples))
    k_grid = stiffness[None, :, None]
    for start in range(0, frequency.size, rows):
        block = slice(start, min(start + rows, frequency.size))
        omega = 2.0 * math.pi * frequency[block][:, None, None]
        half_period = math.pi / omega
        angle = math.pi * fraction[None, None, :]            # omega t, t in (-T/4, T/4)
        link = sine_derivatives(amplitude, omega, angle)      # qdot_l > 0 on this interval
        top = sine_derivatives(amplitude, omega[..., 0], 0.5 * math.pi)  # reversal at T/4
        for with_friction in (False, True):
            wanted = [c for c in selected if c.friction == with_friction]
            if not wanted:
                continue
            torque, speed = drive_demand(link, k_grid, model, with_friction, 1.0)
            if with_friction:
                result.max_actuator_speed[block] = np.max(np.abs(speed), axis=-1)
            spring_before = (model.link_inertia * top[2] + model.gravity_stiffness
                             * math.sin(amplitude) + model.link_coulomb_friction)
            step = -2.0 * model.link_coulomb_friction / stiffness[None, :]
            for case in wanted:
                power = drive_power(torque, speed, model, case.electrical)
                smooth = np.sum(reduce_power(power, convention), axis=-1) * (
                    half_period[..., 0] / samples)
                jump = step_energy(spring_before, step, stiffness[None, :], model, case,
                                   convention) if with_friction else 0.0
                result.energy[case.name][block] = 2.0 * (smooth + jump)
        if progress is not None:
            progress(block.stop, frequency.size)
    return result


def optimal_stiffness(energy_map, case, frequency):
    """Return the grid K_s (N*m/rad) of least energy at the grid frequency nearest f (Hz)."""
    row = int(np.argmin(np.abs(energy_map.frequency - frequency)))
    return float(energy_map.stiffness[np.argmin(energy_map.energy[case][row])])


def summarise(energy_map, model, frequencies=(1.2, 1.6, 2.0, 2.5, 3.0, 3.5)):
    """Per case and frequency: optimal K_s and its ratio to the eq. (2) and 2nd-mode stiffness."""
    summary = {}
    for case, energy in energy_map.energy.items():
        rows = []
        for f in frequencies:
            row = int(np.argmin(np.abs(energy_map.frequency - f)))
            omega = 2.0 * math.pi * energy_map.frequency[row]
            best = int(np.argmin(energy[row]))
            k_best = float(energy_map.stiffness[best])
            k_anti = (float(antiresonance_stiffness(omega, model))
                      if omega > min_antiresonance_omega(model) else math.nan)
            k_mode = float(natural_mode_stiffness(omega, model))
            rows.append({
                'frequency_hz': float(energy_map.frequency[row]),
                'optimal_stiffness': k_best,
                'energy_j': float(energy[row, best]),
                'antiresonance_stiffness': k_anti,
                'ratio_to_antiresonance': k_best / k_anti,
                'second_mode_stiffness': k_mode,
                'ratio_to_second_mode': k_best / k_mode,
                'energy_at_antiresonance_j': _energy_at(energy_map, energy[row], k_anti),
            })
        summary[case] = rows
    return summary


def _energy_at(energy_map, row_energy, stiffness):
    if not (math.isfinite(stiffness) and energy_map.stiffness[0] <= stiffness
            <= energy_map.stiffness[-1]):
        return math.nan
    return float(np.interp(stiffness, energy_map.stiffness, row_energy))
