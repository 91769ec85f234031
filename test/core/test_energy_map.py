"""The paper's Section 3.3 statements, tested on the default map (10 deg)."""

import math

import numpy as np
import pytest

from vts_control.core.energy import energy_per_oscillation
from vts_control.core.energy_map import compute_energy_map, optimal_stiffness, summarise
from vts_control.core.natural_dynamics import (
    antiresonance_frequency, antiresonance_stiffness, natural_frequencies, natural_mode_stiffness)
from vts_control.core.parameters import ModelParameters
from vts_control.core.trajectory import Multisine

MODEL = ModelParameters()
HZ = 2 * math.pi


@pytest.fixture(scope='module')
def energy_map():
    stiffness = np.arange(10.0, 401.0, 1.0)
    frequency = np.round(np.arange(0.2, 4.0 + 1e-9, 0.01), 2)
    return compute_energy_map(MODEL, stiffness, frequency, math.radians(10))


def _along_frequency(energy_map, case, stiffness):
    column = int(np.argmin(np.abs(energy_map.stiffness - stiffness)))
    return energy_map.frequency, energy_map.energy[case][:, column]


def _is_local_minimum_near(f, energy, f_curve, tolerance=0.01, contrast=3.0):
    """
    Tell whether energy(f) has a clear minimum within `tolerance` (relative) of f_curve.

    Clear: `contrast` times deeper than everywhere 5-10 % away from the curve.
    """
    near = np.abs(f / f_curve - 1.0) <= tolerance
    ring = (np.abs(f / f_curve - 1.0) > 0.05) & (np.abs(f / f_curve - 1.0) < 0.10)
    return bool(near.any() and ring.any()
                and contrast * energy[near].min() < energy[ring].min())


def test_map_equals_point_by_point(energy_map):
    frequency, stiffness = np.array([0.5, 1.6, 2.5, 3.5]), np.array([50.0, 71.0, 150.0, 300.0])
    fine = compute_energy_map(MODEL, stiffness, frequency, math.radians(10), samples=2048)
    for case in energy_map.energy:
        for row, f in enumerate(frequency):
            for col, k in enumerate(stiffness):
                point = energy_per_oscillation(Multisine.sine(math.radians(10), f), k, MODEL,
                                               case, samples_per_period=4096).energy
                assert fine.energy[case][row, col] == pytest.approx(point, rel=1e-5)
        # the default map (128 samples per half period) is within 0.05 % of it
        rows = np.searchsorted(energy_map.frequency, frequency - 1e-9)
        cols = np.searchsorted(energy_map.stiffness, stiffness - 1e-9)
        assert energy_map.energy[case][np.ix_(rows, cols)] == pytest.approx(
            fine.energy[case], rel=5e-4)


def test_ideal_minima_along_both_natural_frequencies_and_antiresonance(energy_map):
    for k in (50.0, 100.0, 150.0):
        f, energy = _along_frequency(energy_map, 'ideal', k)
        low, high = natural_frequencies(k, MODEL)
        for curve in (low, antiresonance_frequency(k, MODEL), high):
            assert _is_local_minimum_near(f, energy, curve / HZ), (k, curve / HZ)


def test_friction_clear_minimum_only_along_antiresonance(energy_map):
    for k in (50.0, 100.0, 150.0, 250.0):
        f, energy = _along_frequency(energy_map, 'friction', k)
        f_a = antiresonance_frequency(k, MODEL) / HZ
        assert abs(f[np.argmin(energy)] / f_a - 1.0) < 0.01
        low, high = natural_frequencies(k, MODEL)
        for curve in (low, high):
            assert not _is_local_minimum_near(f, energy, curve / HZ), (k, curve / HZ)


def test_electrical_losses_minimum_follows_the_second_natural_mode(energy_map):
    for f in (1.2, 1.6, 2.0, 2.5, 3.0, 3.5):
        k_mode = float(natural_mode_stiffness(f * HZ, MODEL))
        assert optimal_stiffness(energy_map, 'electrical', f) == pytest.approx(k_mode, rel=0.03)


def test_all_losses_antiresonance_best_to_about_2_hz_then_toward_the_second_mode(energy_map):
    summary = {row['frequency_hz']: row for row in summarise(
        energy_map, MODEL, (1.2, 1.4, 1.6, 1.8, 2.0, 2.5, 3.0, 3.5))['all']}
    for f in (1.2, 1.4, 1.6, 1.8):
        assert summary[f]['ratio_to_antiresonance'] == pytest.approx(1.0, abs=0.03)
    for f in (1.2, 1.6, 2.0):
        # at or below 2 Hz, operating at eq. (2) costs at most 6 % more than the optimum
        assert summary[f]['energy_at_antiresonance_j'] <= 1.06 * summary[f]['energy_j']
    ratios = [summary[f]['ratio_to_antiresonance'] for f in (2.0, 2.5, 3.0, 3.5)]
    assert all(a > b for a, b in zip(ratios, ratios[1:]))      # moves away with frequency
    for f in (2.5, 3.0, 3.5):
        k = summary[f]['optimal_stiffness']
        k_anti = antiresonance_stiffness(f * HZ, MODEL)
        assert summary[f]['second_mode_stiffness'] < k < k_anti   # between the two curves
        assert k / k_anti < 0.85


def test_fit_region_flagged(energy_map):
    assert 9.0 < energy_map.friction_fit_speed_limit < 10.5
    assert energy_map.nonpassive.any() and not energy_map.nonpassive.all()
