"""The gain design on the sampled, delayed loop, its eigen-check and the damped hold's."""

from dataclasses import replace
import math

import numpy as np
import pytest
from vts_control.core.damped_hold import hold_gains
from vts_control.core.errors import UnstableGainsError
from vts_control.core.gain_check import check_stiffnesses, validate_gains
from vts_control.core.gains import CLASSIC_GAINS, LinkControlGains
from vts_control.core.link_control import LinkController
from vts_control.core.loop_analysis import hold_loop, observer_loop, pole_table, spectral_radius
from vts_control.core.loop_design import (
    command_segments, design_schedule, joint_matrices, kalman_gain, propagation,
    state_feedback, zoh)
from vts_control.core.parameters import ModelParameters, RodParameters

MODEL, ROD, GAINS = ModelParameters(), RodParameters(), LinkControlGains()


def test_a_command_acts_one_delay_after_its_sample_and_is_held():
    # d = one period: over [t_k, t_k+1] the command of t_(k-1) acts (lag 1)
    assert command_segments(0.0, 1e-3, 1e-3, 1e-3) == [(1, pytest.approx(1e-3))]
    # d = 1.5 periods: half a period of lag 2, then lag 1
    runs = command_segments(0.0, 1e-3, 1.5e-3, 1e-3)
    assert [lag for lag, _ in runs] == [2, 1]
    assert [length for _, length in runs] == pytest.approx([0.5e-3, 0.5e-3])
    # no delay: the command of t_k itself
    assert command_segments(0.0, 1e-3, 0.0, 1e-3)[0][0] == 0


def test_propagation_over_held_commands_is_the_zero_order_hold():
    a, b = joint_matrices(MODEL, 70.8)
    phi, gammas = propagation(a, b, 0.0, 1e-3, 1e-3, 1e-3, 4)
    exact_phi, exact_gamma = zoh(a, b, 1e-3)
    assert np.allclose(phi, exact_phi) and np.allclose(gammas[1], exact_gamma)
    assert np.allclose(np.delete(gammas, 1, axis=0), 0.0)


@pytest.mark.parametrize('stiffness', [37.5, 70.8, 375.0])
def test_the_delayed_loop_has_the_placed_poles(stiffness):
    feedback = state_feedback(MODEL, stiffness, GAINS)
    observer = kalman_gain(MODEL, stiffness, GAINS).ravel()
    rows = pole_table(observer_loop(MODEL, stiffness, 1e-3, 1e-3, feedback, observer), 1e-3)
    for bandwidth, damping in ((GAINS.link_bandwidth, GAINS.link_damping),
                               (GAINS.drive_bandwidth, GAINS.drive_damping)):
        assert any(math.isclose(f, bandwidth, rel_tol=1e-3) and math.isclose(
            zeta, damping, rel_tol=1e-3) for _, f, zeta in rows), rows


def test_the_schedule_interpolates_the_design_and_meets_it_on_the_grid():
    schedule = design_schedule(MODEL, ROD, GAINS)
    stiffness = math.exp(schedule.log_stiffness[5])
    feedback, observer = schedule.at(stiffness)
    assert feedback == pytest.approx(list(state_feedback(MODEL, stiffness, GAINS)), rel=1e-9)
    assert observer == pytest.approx(list(kalman_gain(MODEL, stiffness, GAINS).ravel()),
                                     rel=1e-9, abs=1e-12)


def test_default_gains_are_stable_over_the_rod_range_with_a_period_of_margin():
    schedule = validate_gains(MODEL, ROD, GAINS, 1e-3)
    for stiffness in check_stiffnesses(ROD):
        for plant_delay in (1e-3, 2e-3):
            matrix = observer_loop(MODEL, stiffness, 1e-3, 1e-3, *schedule.at(stiffness),
                                   plant_delay=plant_delay)
            assert spectral_radius(matrix) < 1.0
    validate_gains(MODEL, ROD, CLASSIC_GAINS, 1e-3)


@pytest.mark.parametrize('gains, name', [
    (replace(CLASSIC_GAINS, drive_bandwidth=30.0), 'drive_bandwidth = 30.0'),
    (replace(GAINS, drive_bandwidth=200.0, link_bandwidth=50.0, delay_margin=3.0),
     'drive_bandwidth = 200.0'),
])
def test_unstable_gains_are_refused_with_the_value_and_the_pole(gains, name):
    with pytest.raises(UnstableGainsError) as error:
        validate_gains(MODEL, ROD, gains, 1e-3)
    text = str(error.value)
    assert name in text and 'K_s = ' in text and 'ms late' in text
    magnitude = float(text.split('|z| = ')[1].split(',')[0])
    assert magnitude >= 1.0


def test_set_gains_refuses_and_keeps_the_running_gains():
    controller = LinkController(MODEL, ROD, GAINS)
    with pytest.raises(UnstableGainsError, match=r'\|z\| = 1\.'):
        controller.set_gains(replace(CLASSIC_GAINS, drive_bandwidth=30.0))
    assert controller.gains == GAINS


def test_the_damped_hold_is_stable_and_damped_over_the_whole_rod_range():
    for stiffness in np.geomspace(37.5, 375.0, 25):
        for plant_delay in (1e-3, 2e-3):
            matrix = hold_loop(MODEL, stiffness, 1e-3, 1e-3,
                               hold_gains(MODEL, stiffness, GAINS), plant_delay)
            assert spectral_radius(matrix) < 1.0
            slow = [zeta for _, f, zeta in pole_table(matrix, 1e-3) if f < 10.0]
            assert min(slow) > 0.25, (stiffness, plant_delay, slow)
        # a fault often comes with late commands: the hold stands 20 ms of latency
        for plant_delay in (5e-3, 10e-3, 20e-3):
            matrix = hold_loop(MODEL, stiffness, 1e-3, 1e-3,
                               hold_gains(MODEL, stiffness, GAINS), plant_delay)
            assert spectral_radius(matrix) < 1.0, (stiffness, plant_delay)
