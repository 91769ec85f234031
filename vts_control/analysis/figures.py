"""Paper-style figures: energy maps (Figures 2-3), frequency sweeps (11), the rod map (4)."""

import math

import matplotlib

matplotlib.use('Agg')
from matplotlib.colors import LogNorm  # noqa: E402  (the backend must be chosen first)
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from vts_control.core.energy import LOSS_CASES  # noqa: E402
from vts_control.core.natural_dynamics import (  # noqa: E402
    antiresonance_frequency, natural_frequencies)

HZ = 1.0 / (2.0 * math.pi)


def _save(figure, path):
    figure.tight_layout()
    figure.savefig(path, dpi=110)
    plt.close(figure)
    return path


def plot_energy_map(energy_map, case, model, path):
    """One case of the map: log colour scale with n1, n2 and antiresonance curves."""
    energy = energy_map.energy[case]
    figure, axes = plt.subplots(figsize=(6.4, 4.8))
    positive = energy[energy > 0]
    low = max(float(positive.min()), 1e-4) if positive.size else 1e-4
    mesh = axes.pcolormesh(energy_map.frequency, energy_map.stiffness, energy.T,
                           norm=LogNorm(vmin=low, vmax=max(float(energy.max()), low * 10)),
                           shading='auto', cmap='viridis')
    figure.colorbar(mesh, ax=axes, label='energy per oscillation [J]')
    stiffness = energy_map.stiffness
    first, second = natural_frequencies(stiffness, model)
    for values, style, label in ((first * HZ, '--', 'natural frequency 1'),
                                 (antiresonance_frequency(stiffness, model) * HZ, '-',
                                  'antiresonance (2)'),
                                 (second * HZ, ':', 'natural frequency 2')):
        axes.plot(values, stiffness, style, color='white', linewidth=1.2, label=label)
    axes.set_xlim(energy_map.frequency[0], energy_map.frequency[-1])
    axes.set_ylim(stiffness[0], stiffness[-1])
    axes.set_xlabel('trajectory frequency $f_d$ [Hz]')
    axes.set_ylabel('serial stiffness $K_s$ [N m/rad]')
    axes.set_title(f'{LOSS_CASES[case].title}, {math.degrees(energy_map.amplitude):g} deg, '
                   f'{energy_map.convention}')
    axes.legend(loc='upper left', fontsize=7, framealpha=0.4)
    return _save(figure, path)


def plot_sweep(frequency, energies, model, path, case):
    """Energy per oscillation versus frequency at fixed stiffness (Figure 11)."""
    figure, all_axes = plt.subplots(1, len(energies), figsize=(5.0 * len(energies), 3.8),
                                    squeeze=False)
    for axes, (stiffness, energy) in zip(all_axes[0], energies.items()):
        axes.plot(frequency, energy, color='tab:blue', label=f'{case} (model)')
        f_a = float(antiresonance_frequency(stiffness, model)) * HZ
        axes.axvline(f_a, color='black', label=f'antiresonance {f_a:.3f} Hz')
        best = frequency[int(np.argmin(energy))]
        axes.axvline(best, color='tab:red', linestyle='--', label=f'minimum {best:.3f} Hz')
        axes.set_yscale('log')
        axes.set_xlabel('frequency [Hz]')
        axes.set_ylabel('energy per oscillation [J]')
        axes.set_title(f'K_s = {stiffness:g} N m/rad')
        axes.legend(fontsize=7)
    return _save(figure, path)


def plot_rod_map(length, frequency, path, measured=None):
    """Antiresonance frequency versus active rod length (Figure 4)."""
    figure, axes = plt.subplots(figsize=(6.0, 4.0))
    axes.plot(length * 1e3, frequency, color='tab:blue', label='eq. (2) with eq. (11)')
    if measured is not None:
        axes.plot(measured[0] * 1e3, measured[1], 'o', color='tab:red',
                  label='measured (free oscillation)')
    axes.set_xlabel('active length $q_s$ [mm]')
    axes.set_ylabel('antiresonance frequency [Hz]')
    axes.grid(True, alpha=0.3)
    axes.legend()
    return _save(figure, path)


def plot_run(data, path, title=''):
    """Paper-style run figure (Figures 6, 9, 10): angles, counter bearing, mechanical power."""
    figure, axes = plt.subplots(3, 1, figsize=(8.0, 7.5), sharex=True)
    times, names, position, velocity, effort = data['joint_states']
    axes[0].plot(times, np.degrees(position[:, names.index('link')]), color='tab:blue',
                 label='link $q_l$')
    axes[0].plot(times, np.degrees(position[:, names.index('drive')]), color='tab:red',
                 label='actuator $q_a$')
    axes[0].set_ylabel('angle [deg]')
    axes[0].legend(loc='upper right', fontsize=8)
    state = data.get('stiffness/state')
    if state is not None:
        ts, sn, sp, _, _ = state
        axes[1].plot(ts, 1e3 * sp[:, sn.index('desired_bearing_position')], color='tab:red',
                     label='desired $q_{s,d}$')
        axes[1].plot(ts, 1e3 * sp[:, sn.index('bearing_position')], color='tab:blue',
                     label='actual $q_s$')
    else:
        axes[1].plot(times, 1e3 * position[:, names.index('bearing')], color='tab:blue',
                     label='actual $q_s$')
    axes[1].set_ylabel('counter bearing [mm]')
    axes[1].legend(loc='upper right', fontsize=8)
    power = effort[:, names.index('drive')] * velocity[:, names.index('drive')]
    axes[2].plot(times, power, color='tab:blue', linewidth=0.7)
    axes[2].set_ylabel('mechanical power [W]')
    axes[2].set_xlabel('time [s]')
    axes[0].set_title(title)
    for axis in axes:
        axis.grid(True, alpha=0.3)
    return _save(figure, path)
