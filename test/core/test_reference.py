"""The reference pieces: the vectorised positions equal the per-point derivatives (pure Python)."""

import math

import numpy as np
import pytest
from vts_control.core.entry_pieces import Offset
from vts_control.core.reference import Blend, Hold, positions, Shifted, SplineTrajectory
from vts_control.core.trajectory import Multisine, SineComponent

TIMES = np.arange(101) * 0.01
SPLINE = SplineTrajectory(TIMES, np.radians(5.0) * np.sin(2 * math.pi * 1.6 * TIMES), 3.0)
TONES = Shifted(Multisine((SineComponent(0.1, 1.6), SineComponent(0.05, 0.8, 0.3)), 0.02), 2.0)
PIECES = {
    'hold': Hold(0.2),
    'spline (held before and after)': SPLINE,
    'multisine': TONES,
    'blend': Blend(Hold(0.1), SPLINE, 3.0, 1.0),
    'switch (no duration)': Blend(TONES, SPLINE, 3.5, 0.0),
    'nested blends': Blend(Blend(Hold(0.0), TONES, 2.0, 1.0), SPLINE, 3.2, 0.5),
    'no positions of its own': Offset(TONES, 0.01, 0.02, 4.0),
    'blend of one without': Blend(Offset(TONES, 0.01, 0.02, 4.0), TONES, 4.0, 1.0),
}


@pytest.mark.parametrize('name', PIECES)
def test_positions_equal_the_derivatives_point_by_point(name):
    piece = PIECES[name]
    # the grid, and the instants where a piece switches (blend ends, spline ends)
    times = np.concatenate([np.linspace(0.0, 6.0, 601), [2.0, 3.0, 3.5, 3.7, 4.0, 5.0]])
    expected = [piece.derivatives(float(t))[0] for t in times]
    assert np.allclose(positions(piece, times), expected, rtol=0.0, atol=1e-12)
