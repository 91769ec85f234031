"""
Benchmarks of the stiffness strategy in closed loop (issue 5), figures printed with targets.

Closed loop without ROS (:mod:`closed_loop`): the true plant and encoders of
``vts_sim_node``, one period of command latency and the link controller's control law, at
fixed stiffness (the bearing held by a PD), nominal parameters.

1. Figure 11: energy per oscillation versus frequency at K_s = 75 and 150 N*m/rad (10 deg);
   the minimum must lie within 3 % of the antiresonance (1.635 and 2.167 Hz).
2. Loss-aware selection: electrical energy per oscillation with K_s from eq. (2) against the
   loss-aware choice at 2.0, 2.5 and 3.0 Hz.
3. Tone estimator: bias and RMSE of the frequency against the Cramér-Rao bound for one
   sinusoid in white noise at 20 and 40 dB, and the compute time per update.
"""

import math
import os
import sys
import time

sys.path.insert(0, os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))

from closed_loop import controller_for, PERIOD, run, Scenario  # noqa: E402
import numpy as np  # noqa: E402
from vts_control.core.gains import LinkControlGains  # noqa: E402
from vts_control.core.parameters import ModelParameters, RodParameters  # noqa: E402
from vts_control.core.stiffness_control import stiffness_target  # noqa: E402
from vts_control.core.tone_estimation import Tone, ToneEstimator  # noqa: E402

MODEL, ROD = ModelParameters(), RodParameters()


def energy_at(frequency, stiffness, amplitude_deg=10.0, periods=4, settle=2.0,
              gains=LinkControlGains()):
    """Mechanical and electrical drive energy per oscillation (abs) in closed loop."""
    scenario = Scenario(tones=((math.radians(amplitude_deg), frequency),), stiffness=stiffness,
                        seconds=settle + periods / frequency, settle=settle)
    result = run(scenario, controller_for(gains, PERIOD))
    return result.mechanical, result.electrical


def figure_11():
    """Print the closed-loop energy-frequency minimum at 75 and 150 N*m/rad."""
    print('Figure 11 in closed loop (10 deg; mechanical energy per oscillation):')
    for stiffness, band in ((75.0, (1.40, 1.90)), (150.0, (1.90, 2.45))):
        frequencies = np.arange(band[0], band[1] + 1e-9, 0.025)
        energies = [energy_at(f, stiffness)[0] for f in frequencies]
        i = int(np.argmin(energies))
        # parabolic refinement through the three points around the minimum
        if 0 < i < len(frequencies) - 1:
            y0, y1, y2 = energies[i - 1], energies[i], energies[i + 1]
            shift = 0.5 * (y0 - y2) / (y0 - 2 * y1 + y2)
            best = frequencies[i] + shift * (frequencies[1] - frequencies[0])
        else:
            best = frequencies[i]
        anti = math.sqrt((stiffness + MODEL.gravity_stiffness) / MODEL.link_inertia) / (
            2 * math.pi)
        deviation = best / anti - 1.0
        print(f'  K_s = {stiffness:g}: minimum {energies[i]:.4f} J at {best:.3f} Hz, '
              f'antiresonance {anti:.3f} Hz ({100 * deviation:+.2f} %, target within 3 %: '
              f'{"met" if abs(deviation) <= 0.03 else "MISSED"})')


def loss_aware():
    """Print closed-loop energies with eq. (2) and with the loss-aware stiffness."""
    print('loss-aware selection vs eq. (2), closed loop, 10 deg (electrical energy):')
    print(f'  {"f [Hz]":>6} {"K eq.(2)":>9} {"E_el [J]":>9} {"K loss":>8} {"E_el [J]":>9} '
          f'{"saving":>7}')
    for frequency in (2.0, 2.5, 3.0):
        tone = Tone(frequency, math.radians(10), 0.0, 1.0)
        k_anti = stiffness_target(tone, MODEL, ROD).stiffness
        k_loss = stiffness_target(tone, MODEL, ROD, 'loss_aware').stiffness
        e_anti = energy_at(frequency, k_anti)[1]
        e_loss = energy_at(frequency, k_loss)[1]
        print(f'  {frequency:>6.1f} {k_anti:>9.1f} {e_anti:>9.3f} {k_loss:>8.1f} '
              f'{e_loss:>9.3f} {100 * (1 - e_loss / e_anti):>6.1f}%')


def estimator_accuracy(trials=200):
    """Print bias and RMSE of the frequency estimate against the Cramer-Rao bound."""
    rate, window = 200.0, 800
    t = np.arange(window) / rate
    estimator_times = []
    print(f'tone estimator, one sinusoid (0.1745 rad, 1.6 Hz), N = {window} at {rate:g} Hz:')
    for snr_db in (20.0, 40.0):
        amplitude = 0.1745
        sigma = amplitude / math.sqrt(2.0 * 10 ** (snr_db / 10.0))
        snr = amplitude ** 2 / (2 * sigma ** 2)
        crb = 12.0 * rate ** 2 / ((2 * math.pi) ** 2 * snr * window * (window ** 2 - 1))
        rng = np.random.default_rng(int(snr_db))
        errors = []
        for _ in range(trials):
            phase = rng.uniform(-math.pi, math.pi)
            x = amplitude * np.sin(2 * math.pi * 1.6 * t + phase) + rng.normal(0, sigma, window)
            start = time.perf_counter()
            tone = ToneEstimator(rate, window).estimate(x).tone
            estimator_times.append(time.perf_counter() - start)
            errors.append(tone.frequency - 1.6)
        errors = np.array(errors)
        rmse = float(np.sqrt(np.mean(errors ** 2)))
        print(f'  {snr_db:g} dB: bias {errors.mean():+.2e} Hz, RMSE {rmse:.2e} Hz, '
              f'sqrt(CRB) {math.sqrt(crb):.2e} Hz '
              f'(RMSE / sqrt(CRB) = {rmse / math.sqrt(crb):.2f})')
    print(f'  compute time per update: p50 {1e3 * np.percentile(estimator_times, 50):.2f} ms, '
          f'p99 {1e3 * np.percentile(estimator_times, 99):.2f} ms')


def main():
    """Run the benchmarks."""
    estimator_accuracy()
    figure_11()
    loss_aware()


if __name__ == '__main__':
    main()
