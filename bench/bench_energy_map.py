"""
Benchmark: the full default energy map (4 cases x 391 x 381), vectorised vs a plain loop.

Prints wall time and peak memory of the vectorised map, and the same computation done
point by point (a plain Python loop over the grid calling the same per-point energy
function) measured in the same run. The loop is timed on a sample of grid points and
extrapolated to the whole grid, which is said in the output. Target: map <= 5 s.
"""

import math
import os
import sys
import time
import tracemalloc

import numpy as np

sys.path.insert(0, os.path.dirname(os.path.dirname(os.path.abspath(__file__))))

from vts_control.core.energy import energy_per_oscillation, LOSS_CASES  # noqa: E402
from vts_control.core.energy_map import compute_energy_map  # noqa: E402
from vts_control.core.parameters import ModelParameters  # noqa: E402
from vts_control.core.trajectory import Multisine  # noqa: E402

TARGET_S = 5.0


def main():
    """Run the benchmark and print its figures."""
    model = ModelParameters()
    stiffness = np.arange(10.0, 401.0, 1.0)
    frequency = np.round(np.arange(0.2, 4.0 + 1e-9, 0.01), 2)
    amplitude = math.radians(10)
    points = stiffness.size * frequency.size
    tracemalloc.start()
    start = time.perf_counter()
    result = compute_energy_map(model, stiffness, frequency, amplitude)
    vectorised = time.perf_counter() - start
    _, peak = tracemalloc.get_traced_memory()
    tracemalloc.stop()

    rng = np.random.default_rng(0)
    sample = 200
    rows = rng.integers(0, frequency.size, sample)
    cols = rng.integers(0, stiffness.size, sample)
    start = time.perf_counter()
    worst = 0.0
    for row, col in zip(rows, cols):
        trajectory = Multisine.sine(amplitude, float(frequency[row]))
        for case in LOSS_CASES:
            value = energy_per_oscillation(trajectory, float(stiffness[col]), model, case,
                                           samples_per_period=256).energy
            worst = max(worst, abs(value / result.energy[case][row, col] - 1.0))
    loop = (time.perf_counter() - start) / sample * points

    print(f'energy map: 4 cases x {frequency.size} frequencies x {stiffness.size} stiffnesses '
          f'= {4 * points} energies')
    print(f'  vectorised numpy : {vectorised:7.2f} s   peak memory {peak / 2**20:6.1f} MiB   '
          f'(target <= {TARGET_S:g} s: {"met" if vectorised <= TARGET_S else "MISSED"})')
    print(f'  plain point loop : {loop:7.1f} s   (timed on {sample} random points x 4 cases, '
          f'extrapolated to the grid)')
    print(f'  speed-up         : {loop / vectorised:7.0f} x')
    print(f'  loop vs map, worst relative difference on the sample: {worst:.1e}')


if __name__ == '__main__':
    main()
