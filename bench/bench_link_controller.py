"""
Benchmark of the link controller (issue 4): compute time per step and tracking vs mismatch.

Closed loop without ROS (the same control law the node runs): the true plant and encoders
of ``vts_sim_node``, 10 deg at 1.6 Hz at antiresonance (K_s = 70.8 N*m/rad), the plant's I_l,
m_l and friction scaled by 1 + mismatch against the controller's nominal model.
"""

import math
import os
import sys
import time

import numpy as np

sys.path.insert(0, os.path.dirname(os.path.dirname(os.path.abspath(__file__))))

from vts_control.core.link_control import LinkController, Measurement  # noqa: E402
from vts_control.core.parameters import ModelParameters, RodParameters  # noqa: E402
from vts_control.core.reference import Blend, Hold, Shifted  # noqa: E402
from vts_control.core.trajectory import Multisine  # noqa: E402
from vts_sim_node.plant import Plant, PlantConfig, PlantState  # noqa: E402
from vts_sim_node.sensors import EncoderConfig, Encoders  # noqa: E402


def closed_loop(mismatch, seconds=6.0, stiffness=70.8, physics_step=1e-4, amplitude_deg=10.0,
                result=None, periods=3, encoders=EncoderConfig()):
    """
    Return (RMS error deg, max error deg, per-step controller times in s).

    ``result`` (a dict), when given, also receives the link angle series and the mechanical
    drive energy per oscillation averaged over the last ``periods`` periods (abs convention).
    """
    nominal = ModelParameters()
    factor = 1.0 + mismatch
    true = nominal.scaled(link_inertia=factor, link_mass=factor, link_coulomb_friction=factor,
                          drive_coulomb_friction=factor, drive_stribeck_friction=factor)
    slider = 15.0 / stiffness
    plant = Plant(PlantConfig(model=true, physics_step=physics_step),
                  PlantState(0.0, 0.0, slider))
    substeps = int(round(1e-3 / physics_step))
    encoders = Encoders(encoders, 1e-3)
    controller = LinkController(nominal, RodParameters())
    reference = Blend(Hold(0.0), Shifted(Multisine.sine(math.radians(amplitude_deg), 1.6), 0.0),
                      0.0, 1.0)
    errors, times, angles, power = [], [], [], []
    for k in range(int(seconds * 1000)):
        t = k * 1e-3
        s = plant.state
        position, velocity = encoders.measure(s.q_l, s.q_a, s.q_s)
        desired = reference.derivatives(t)
        start = time.perf_counter()
        out = controller.command(desired, Measurement(position[0], velocity[0], position[1],
                                                      velocity[1], position[2], velocity[2]))
        times.append(time.perf_counter() - start)
        hold = 2e4 * (slider - position[2]) - 500.0 * velocity[2]
        if t >= 3.0:
            errors.append(desired[0] - s.q_l)
        before = plant.state.energy.mechanical_drive
        plant.step(plant.current_for_torque(out.torque), plant.current_for_force(hold), substeps)
        angles.append(plant.state.q_l)
        power.append((plant.state.energy.mechanical_drive - before) / 1e-3)
    if result is not None:
        result['angles'] = np.array(angles)
        result['energy'] = float(np.sum(np.abs(power[-625 * periods:])) * 1e-3 / periods)
    errors = np.degrees(errors)
    return float(np.sqrt(np.mean(errors ** 2))), float(np.max(np.abs(errors))), times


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
