"""Multisine trajectories: analytic derivatives and link reversals."""

import math

import numpy as np
import pytest

from vts_control.core.errors import ParameterError
from vts_control.core.trajectory import Multisine, SineComponent

DUAL = Multisine((SineComponent(math.radians(10), 1.6, 0.3),
                  SineComponent(math.radians(5), 0.8, -1.1)), offset=0.05)


@pytest.mark.parametrize('order', [1, 2, 3, 4])
def test_analytic_derivatives_match_finite_differences(order):
    t = np.linspace(0.1, 2.0, 37)
    h = 1e-4
    central = (DUAL.derivatives(t + h)[order - 1] - DUAL.derivatives(t - h)[order - 1]) / (2 * h)
    analytic = DUAL.derivatives(t)[order]
    scale = np.max(np.abs(analytic))
    assert np.max(np.abs(central - analytic)) < 1e-6 * scale


def test_values_and_dominant_component():
    q = DUAL.derivatives(0.0)[0, 0]
    assert q == pytest.approx(0.05 + math.radians(10) * math.sin(0.3)
                              + math.radians(5) * math.sin(-1.1))
    assert DUAL.dominant.frequency == 1.6
    assert DUAL.dominant_period == pytest.approx(0.625)


def test_reversals_are_zeros_of_the_velocity():
    reversals = DUAL.velocity_reversals(0.0, 2.5)
    assert len(reversals) >= 4
    assert np.max(np.abs(DUAL.derivatives(reversals)[1])) < 1e-10
    sine = Multisine.sine(0.1, 1.0)
    assert sine.velocity_reversals(0.0, 1.0) == pytest.approx([0.25, 0.75], abs=1e-12)


@pytest.mark.parametrize('kwargs, field', [
    ({'amplitude': -1.0, 'frequency': 1.0}, 'amplitude'),
    ({'amplitude': 1.0, 'frequency': 0.0}, 'frequency'),
    ({'amplitude': float('nan'), 'frequency': 1.0}, 'amplitude'),
    ({'amplitude': 1.0, 'frequency': 1.0, 'phase': float('inf')}, 'phase')])
def test_invalid_components_name_the_field(kwargs, field):
    with pytest.raises(ParameterError, match=field):
        SineComponent(**kwargs)
