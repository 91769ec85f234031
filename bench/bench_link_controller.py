"""
Benchmark of the link controller (issue 4): compute time per step and tracking vs mismatch.

Closed loop without ROS (the same control law the node runs, :mod:`closed_loop`): the true
plant and encoders of ``vts_sim_node``, one period of command latency, 10 deg at 1.6 Hz at
antiresonance (K_s = 70.8 N*m/rad), the plant's I_l, m_l and friction scaled by
1 + mismatch against the controller's nominal model.
"""

import math
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))

from closed_loop import controller_for, PERIOD, reference_for, run, Scenario  # noqa: E402
import numpy as np  # noqa: E402
from vts_control.core.gains import LinkControlGains  # noqa: E402
from vts_sim_node.sensors import EncoderConfig  # noqa: E402


def closed_loop(mismatch, seconds=6.0, stiffness=70.8, physics_step=1e-4, amplitude_deg=10.0,
                result=None, periods=3, encoders=EncoderConfig(), gains=LinkControlGains()):
    """
    Return (RMS error deg, max error deg, per-step controller times in s).

    ``result`` (a dict), when given, also receives the link angle after each period and the
    mechanical drive energy per oscillation over the last ``periods`` periods (abs, at the
    physics step).
    """
    scenario = Scenario(tones=((math.radians(amplitude_deg), 1.6),), stiffness=stiffness,
                        seconds=seconds, settle=seconds - periods / 1.6, mismatch=mismatch,
                        encoders=encoders, physics_step=physics_step)
    outcome = run(scenario, controller_for(gains, PERIOD))
    angles = np.array(outcome.series['angle'])       # q_l at t_(k+1)
    if result is not None:
        result['angles'], result['energy'] = angles, outcome.mechanical
    reference = reference_for(scenario)
    first = int(round(3.0 / PERIOD))
    errors = np.degrees([reference(k * PERIOD)[0] - angles[k - 1]
                         for k in range(first, len(angles))])
    return float(np.sqrt(np.mean(errors ** 2))), float(np.max(np.abs(errors))), outcome.times


def main():
    """Print the compute time and the mismatch table."""
    print('link controller, 10 deg at 1.6 Hz at antiresonance, plant I_l, m_l and friction '
          'scaled by 1 + mismatch')
    print(f'{"mismatch":>9} {"RMS [deg]":>10} {"max [deg]":>10}')
    all_times = []
    for mismatch in (0.0, 0.05, 0.10, 0.20, -0.05, -0.10, -0.20):
        rms, peak, times = closed_loop(mismatch)
        all_times += times
        print(f'{100 * mismatch:>8.0f}% {rms:>10.4f} {peak:>10.4f}')
    micro = np.array(all_times) * 1e6
    print(f'controller compute time per step: p50 {np.percentile(micro, 50):.1f} us, '
          f'p99 {np.percentile(micro, 99):.1f} us (budget 1000 us at 1 kHz)')
    print('targets: RMS <= 0.05 deg nominal; <= 0.2 deg (max <= 0.5 deg) at +-10 %')


if __name__ == '__main__':
    main()
