"""Eq. (2), the natural frequencies of the linearised system and the rod map (11)."""

import math

import numpy as np
import pytest
from scipy.linalg import eigh

from vts_control.core.errors import InfeasibleError
from vts_control.core.natural_dynamics import (
    antiresonance_frequency, antiresonance_stiffness, min_antiresonance_omega,
    natural_frequencies, natural_mode_stiffness, stiffness_matrices)
from vts_control.core.parameters import ModelParameters, RodParameters
from vts_control.core.rod import length_from_stiffness, stiffness_from_length, stiffness_range

MODEL = ModelParameters()
HZ = 2 * math.pi


def test_antiresonance_matches_the_paper():
    assert antiresonance_frequency(75.0, MODEL) / HZ == pytest.approx(1.635, abs=5e-4)
    assert antiresonance_frequency(150.0, MODEL) / HZ == pytest.approx(2.167, abs=5e-4)


def test_inverse_and_its_positivity_limit():
    assert antiresonance_stiffness(1.6 * HZ, MODEL) == pytest.approx(70.8, abs=0.05)
    for k in (10.0, 75.0, 400.0):
        assert antiresonance_stiffness(antiresonance_frequency(k, MODEL), MODEL) == (
            pytest.approx(k))
    assert min_antiresonance_omega(MODEL) / HZ == pytest.approx(0.807, abs=5e-4)
    with pytest.raises(InfeasibleError, match='0.807'):
        antiresonance_stiffness(0.80 * HZ, MODEL)


@pytest.mark.parametrize('stiffness', [1.0, 10.0, 56.3, 75.0, 150.0, 400.0, 5000.0])
def test_natural_frequencies_are_the_eigenvalues(stiffness):
    mass, spring = stiffness_matrices(stiffness, MODEL)
    expected = np.sqrt(eigh(spring, mass, eigvals_only=True))
    low, high = natural_frequencies(stiffness, MODEL)
    assert [low, high] == pytest.approx(expected, rel=1e-10)
    assert low < antiresonance_frequency(stiffness, MODEL) < high


def test_natural_mode_stiffness_inverts_the_natural_frequencies():
    for k in (10.0, 44.0, 150.0, 300.0):
        _, high = natural_frequencies(k, MODEL)
        assert natural_mode_stiffness(high, MODEL) == pytest.approx(k, rel=1e-9)
    assert math.isnan(float(natural_mode_stiffness(0.7 * HZ, MODEL)))


def test_rod_map_and_inverse():
    rod = RodParameters()
    assert stiffness_from_length(0.2, rod) == pytest.approx(75.0)
    assert length_from_stiffness(75.0, rod) == pytest.approx(0.2)
    assert stiffness_range(rod) == pytest.approx((37.5, 375.0))
    with pytest.raises(InfeasibleError):
        stiffness_from_length(0.0, rod)
