"""Velocities spanned across a gap in the states (eq. (1) at both ends, the observer's before)."""

import math

import pytest

from vts_control.core.gap_span import spanned_velocities
from vts_control.core.measurement import Measurement
from vts_control.core.parameters import ModelParameters

MODEL, STIFFNESS = ModelParameters(), 70.8


def swing(seconds, q0=math.radians(5.0), drive=0.0, step=1e-5):
    """Integrate the link on the spring, the drive held at ``drive``; return [(t, q, v)]."""
    def acceleration(q):
        return (STIFFNESS * (drive - q) - MODEL.gravity_stiffness * math.sin(q)) / (
            MODEL.link_inertia)
    q, v, out = q0, 0.0, []
    for k in range(int(round(seconds / step)) + 1):
        out.append((k * step, q, v))
        v += 0.5 * step * acceleration(q)
        q += step * v
        v += 0.5 * step * acceleration(q)
    return out


@pytest.mark.parametrize('gap, within', [(0.05, 5e-4), (0.1, 4e-3), (0.15, 0.02)])
@pytest.mark.parametrize('start', [0.0, 0.05, 0.1, 0.2, 0.3])
def test_a_swinging_link_is_spanned_to_well_below_an_encoder_count(gap, within, start):
    path = swing(0.5)
    i = int(round(start / 1e-5))
    begin, end = path[i], path[i + int(round(gap / 1e-5))]
    before = (begin[1], begin[2], 0.0, 0.0, 0.0, 0.0)
    after = Measurement(end[1], 0.0, 0.0, 0.0, 15.0 / STIFFNESS, 0.0)
    link, drive = spanned_velocities(before, end[0] - begin[0], after, STIFFNESS, MODEL)
    # one count per period on the 2^16 encoder is 0.096 rad/s; the swing peaks at 0.9 rad/s
    # (measured: at most 1.5e-4, 2.4e-3 and 1.2e-2 rad/s)
    assert link == pytest.approx(end[2], abs=within) and drive == 0.0


def test_a_drive_at_constant_acceleration_is_spanned_exactly():
    v0, a, h = 0.2, 3.0, 0.06
    before = (0.0, 0.0, 0.1, v0, 0.0, 0.0)
    after = Measurement(0.0, 0.0, 0.1 + v0 * h + 0.5 * a * h * h, 0.0, 0.2, 0.0)
    assert spanned_velocities(before, h, after, STIFFNESS, MODEL).drive == pytest.approx(
        v0 + a * h)
