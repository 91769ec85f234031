"""Back onto a trajectory after a gap: the settled correction, alone and in closed loop."""

import functools
import math

from closed_loop import controller_for, reference_for, run, Scenario
import numpy as np
import pytest
from vts_control.core.entry_correction import Corrected, corrected, uncorrected
from vts_control.core.entry_pieces import stop_weights
from vts_control.core.gains import LinkControlGains
from vts_control.core.parameters import ModelParameters, RodParameters
from vts_control.core.reference import Shifted
from vts_control.core.trajectory import Multisine, SineComponent

TONES = ((math.radians(5.0), 1.6), (math.radians(5.0), 2.4))
TARGET = Shifted(Multisine(tuple(SineComponent(a, f) for a, f in TONES)), 0.0)
WEIGHTS = stop_weights(ModelParameters(), RodParameters(), 70.8)


def test_a_correction_starts_at_the_offset_and_ends_on_the_target():
    offsets = (1e-3, 0.05, 2.5, 100.0)
    piece = Corrected(TARGET, offsets, 5.0, 0.4)
    start = np.subtract(piece.derivatives(5.0), TARGET.derivatives(5.0))
    assert start[:4] == pytest.approx(offsets, abs=1e-9)
    for t in (5.4, 5.41, 6.0):
        assert piece.derivatives(t) == pytest.approx(TARGET.derivatives(t), abs=1e-9)
    assert piece.finished(5.4) and uncorrected(piece) is TARGET
    times = np.linspace(4.9, 5.5, 13)
    assert piece.positions(times) == pytest.approx(
        [piece.derivatives(float(t))[0] for t in times], abs=1e-12)


def test_the_gentlest_correction_is_neither_the_shortest_nor_a_swing():
    motion = np.add(TARGET.derivatives(5.0), (1e-3, 0.05, 2.5, 100.0, 0.0))
    piece = corrected(motion, TARGET, 5.0, 2.0, WEIGHTS)
    assert 0.05 < piece.duration < 2.0
    tau = np.linspace(0.0, piece.duration, 200)
    assert np.max(np.abs(piece.offset(tau)[0])) < math.radians(15.0)   # 26 deg unweighed


def test_a_correction_that_leaves_the_command_limits_is_refused():
    # at 59.9 deg moving outwards: every duration passes 60 deg first
    far = np.add(TARGET.derivatives(5.0), (math.radians(59.9), 3.0, 0.0, 0.0, 0.0))
    assert corrected(far, TARGET, 5.0, 2.0, WEIGHTS) is None


MOTIONS = {'Figure 7': ((math.radians(10.0), 1.6), (math.radians(5.0), 0.8)),
           'dual sine 1.6 + 2.4 Hz': TONES}


@functools.lru_cache(maxsize=None)
def steady_peak(name):
    """Return the drive torque peak (N*m) of the motion undisturbed, after 4.5 s."""
    return run(Scenario(tones=MOTIONS[name], seconds=7.0, settle=4.5),
               controller_for(LinkControlGains())).peak_torque


@pytest.mark.parametrize('name, at, missing, before', [
    ('Figure 7', 5.0, 100, 3.00), ('Figure 7', 5.938, 100, 1.70),
    ('dual sine 1.6 + 2.4 Hz', 5.417, 50, 1.39), ('dual sine 1.6 + 2.4 Hz', 5.469, 50, 1.23)])
def test_a_gap_in_a_motion_of_several_tones_re_enters_within_the_bound(
        name, at, missing, before):
    # the worst phases of 12 (bench/bench_restarts.py --events gap) with the re-entry before
    # the correction: ``before`` x the steady peak; issue 11's bound is 1.2x. A driver that
    # holds the last command through the gap (no watchdog): the correction may step q4
    tones, steady = MOTIONS[name], steady_peak(name)
    scenario = Scenario(tones=tones, seconds=at + 3.0, settle=4.5, gaps=((at, missing),),
                        watchdog=None)
    result = run(scenario, controller_for(LinkControlGains()))
    assert result.series['reentered'], 'the gap was not long enough to re-enter'
    t = np.array(result.series['t'])
    after = t >= at
    assert np.abs(np.array(result.series['torque'])[after]).max() <= 1.2 * steady
    commanded = reference_for(scenario)
    off = np.array(result.series['link'])[after] - [commanded(x)[0] for x in t[after]]
    assert np.degrees(np.abs(off).max()) <= 3.0          # the re-entry before: 9.2 deg
