"""
Benchmarks of the simulated hardware (issue 3), each figure printed with its target.

1. plant-only speed as a multiple of real time at the default physics step;
2. integration accuracy against a fine-step reference (energy per oscillation, link angle);
3. lock-step steps/s of the graph composed (one process, one executor) and in processes;
4. real-time mode at 1 kHz: share of periods on time, period jitter p50/p99, CPU per node.
"""

import math
import os
import sys
import time

import numpy as np

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
sys.path.insert(0, ROOT)
sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from vts_control.nodes.transport import ensure_localhost_discovery  # noqa: E402, I100
ensure_localhost_discovery()
from domains import bench_domain  # noqa: E402, I100 (after the sys.path line)
os.environ.setdefault('ROS_DOMAIN_ID', str(bench_domain(12, 4)))

from vts_control.core.friction import smooth_sign, smooth_sign_rates  # noqa: E402
from vts_control.core.inverse_dynamics import actuator_motion, actuator_torque  # noqa: E402
from vts_control.core.parameters import ModelParameters  # noqa: E402
from vts_control.core.trajectory import Multisine  # noqa: E402
from vts_sim_node.plant import Plant, PlantState  # noqa: E402
from vts_sim_node.plant_config import PlantConfig  # noqa: E402
from graph_speed import lockstep_composed, lockstep_processes, realtime  # noqa: E402, I100


IDEAL_ENCODERS = {'link_counts_per_rev': 1e9, 'drive_counts_per_rev': 1e9,
                  'bearing_resolution': 1e-9}


def closed_loop_accuracy():
    """
    Rows (K_s, dt, link error deg, E, E_ref, relative error) with the link controller, detuned.

    The sensors are ideal here (no quantisation): this measures the integrator. At
    antiresonance the closed loop has no converged reference (see :func:`antiresonance_spread`).
    """
    from bench_link_controller import closed_loop
    from vts_sim_node.sensors import EncoderConfig
    ideal = EncoderConfig(**IDEAL_ENCODERS)
    rows, reference = [], {}
    closed_loop(0.0, 5.0, 56.3, 1e-5, 5.0, reference, encoders=ideal)
    for step in (1e-4, 2e-4):
        run = {}
        closed_loop(0.0, 5.0, 56.3, step, 5.0, run, encoders=ideal)
        error = math.degrees(float(np.max(np.abs(run['angles'] - reference['angles']))))
        rows.append((56.3, step, error, run['energy'], reference['energy'],
                     abs(run['energy'] / reference['energy'] - 1.0)))
    return rows


def antiresonance_spread(ideal, steps=(1e-4, 2e-5, 1e-5), seconds=20.0, periods=25):
    """
    Energy per oscillation in closed loop at antiresonance (70.8), mean of 25 periods, per dt.

    The drive sticks and slips under the feedback, so the run depends on where each stick
    event falls: fine steps disagree among themselves, with ideal sensors as with the
    default encoders (whose rounding of every sample adds its own sensitivity).
    """
    from bench_link_controller import closed_loop
    from vts_sim_node.sensors import EncoderConfig
    encoders = EncoderConfig(**IDEAL_ENCODERS) if ideal else EncoderConfig()
    energies = {}
    for step in steps:
        run = {}
        closed_loop(0.0, seconds, 70.8, step, 5.0, run, periods=periods, encoders=encoders)
        energies[step] = run['energy']
    return energies


def plant_speed(seconds=5.0):
    """Measure simulated per wall seconds of the plant alone (1 kHz control, default step)."""
    plant = Plant(PlantConfig(), PlantState(q_l=0.1))
    substeps = int(round(1e-3 / plant.config.physics_step))
    start = time.perf_counter()
    for k in range(int(seconds * 1000)):
        plant.step(plant.current_for_torque(10.0 * math.sin(0.01 * k)), 0.0, substeps)
    return seconds / (time.perf_counter() - start), plant.config.physics_step


def run_feed_forward(stiffness, physics_step, periods=3):
    """Drive the plant open loop with the inverse-dynamics torque of 5 deg at 1.6 Hz."""
    model, trajectory = ModelParameters(), Multisine.sine(math.radians(5), 1.6)

    def desired(t):
        link = trajectory.derivatives(t)
        sign = smooth_sign(link[1], 0.3)
        rates = smooth_sign_rates(link[1], link[2], link[3], 0.3)
        motion = actuator_motion(link, stiffness, model, sign, rates)
        return link, motion, float(actuator_torque(motion, model, smoothing=0.3)[0])
    link, motion, _ = desired(0.0)
    plant = Plant(PlantConfig(physics_step=physics_step),
                  PlantState(q_l=link[0, 0], q_a=motion.position[0], q_s=15.0 / stiffness))
    plant.state.v_l, plant.state.v_a = link[1, 0], motion.velocity[0]
    substeps = int(round(1e-3 / physics_step))
    angle, power, cost = [], [], 0.0
    for k in range(int(periods * 625)):
        torque = desired(k * 1e-3 + 0.5e-3)[2]
        before = plant.state.energy.mechanical_drive
        start = time.perf_counter()
        plant.step(plant.current_for_torque(torque), 0.0, substeps)
        cost += time.perf_counter() - start
        angle.append(plant.state.q_l)
        power.append((plant.state.energy.mechanical_drive - before) / 1e-3)
    cost /= periods * 625          # wall time of the plant per 1 ms control period
    energy = float(np.sum(np.abs(power[-625:])) * 1e-3)     # abs convention, last period
    return np.array(angle), energy, cost


def accuracy():
    """Rows (K_s, dt, link error deg, energy J, reference J, relative error, us/step)."""
    rows = []
    for stiffness in (56.3, 70.8, 75.0):
        reference_angle, reference_energy, _ = run_feed_forward(stiffness, 1e-5)
        for step in (1e-4, 2e-4, 5e-4):
            angle, energy, cost = run_feed_forward(stiffness, step)
            error = math.degrees(float(np.max(np.abs(angle - reference_angle))))
            relative = abs(energy / reference_energy - 1.0) if reference_energy > 1e-6 else 0.0
            rows.append((stiffness, step, error, energy, reference_energy, relative, cost * 1e6))
    return rows


def main():
    """Run every benchmark and print the figures next to their targets."""
    speed, step = plant_speed()
    print(f'plant only, physics step {step:g} s: {speed:.1f} x real time '
          f'(target >= 20 x: {"met" if speed >= 20 else "MISSED"})')
    print('integration accuracy vs a 1e-5 s reference (5 deg, 1.6 Hz, feed-forward only):')
    print(f'  {"K_s":>6} {"dt [s]":>7} {"link err [deg]":>15} {"E [J]":>9} {"E_ref [J]":>10} '
          f'{"E err":>7} {"us per 1 ms":>11}')
    for k, dt, err, e, ref, rel, cost in accuracy():
        print(f'  {k:>6.1f} {dt:>7.0e} {err:>15.5f} {e:>9.5f} {ref:>10.5f} {100 * rel:>6.2f}% '
              f'{cost:>11.1f}')
    print('integration accuracy in closed loop, detuned (link controller, 5 deg at 1.6 Hz, '
          'ideal sensors; target 1 % and 0.01 deg at the default step):')
    for k, dt, err, e, ref, rel in closed_loop_accuracy():
        verdict = ('met' if rel <= 0.01 and err <= 0.01 else 'MISSED') if dt == step else ''
        print(f'  {k:>6.1f} {dt:>7.0e} {err:>15.5f} {e:>9.5f} {ref:>10.5f} {100 * rel:>6.2f}% '
              f'{verdict}')
    print('closed loop at antiresonance (70.8 N*m/rad), energy per oscillation, mean of 25 '
          'periods (no converged reference: the fine steps disagree):')
    for ideal in (True, False):
        spread = antiresonance_spread(ideal)
        fine = [e for dt, e in spread.items() if dt < step]
        print(f'  {"ideal sensors" if ideal else "default encoders":>16}: '
              + ', '.join(f'dt {dt:.0e} {e:.4f} J' for dt, e in spread.items())
              + f'; fine steps differ by {100 * (max(fine) / min(fine) - 1):.1f} %, the '
              f'default step is {100 * (spread[step] / np.mean(fine) - 1):+.1f} % from their mean')
    composed = lockstep_composed(full=False)
    print(f'lock-step, composed (sim + link controller + bearing hold): {composed:.0f} '
          f'steps/s (target >= 3000: {"met" if composed >= 3000 else "MISSED"})')
    print(f'  the same with every node on /clock (use_sim_time): '
          f'{lockstep_composed(full=False, sim_time=True):.0f} steps/s')
    print(f'  sim + PD hold of both axes: '
          f'{lockstep_composed(full=False, controller="hold"):.0f} steps/s')
    for count in (1, 2, 4):
        rate = lockstep_composed(full=True, actuators=count)
        print(f'lock-step, composed, {count} actuator(s) (full node set each, one clock): '
              f'{rate:.0f} steps/s ({count * rate:.0f} actuator-steps/s)')
    processes = lockstep_processes()
    print(f'lock-step, one process per node (full node set): {processes:.0f} steps/s '
          f'(target >= 1000: {"met" if processes >= 1000 else "MISSED"})')
    on_time, p50, p99, cpu, rate = realtime()
    print(f'real time at 1 kHz, processes, full node set: {rate:.0f} states/s received, '
          f'{100 * on_time:.1f} % of periods '
          f'within 0.5 ms, jitter p50 {p50:.3f} ms, p99 {p99:.3f} ms')
    print('  CPU per node: ' + ', '.join(f'{n} {100 * c:.0f} %' for n, c in cpu.items()))


if __name__ == '__main__':
    main()
