"""Inverse dynamics (5), (6) and energy per oscillation (7), (10) with the reversal steps."""

from dataclasses import replace
import math

import numpy as np
import pytest

from vts_control.core.energy import (
    energy_per_oscillation, integrate_linear, LOSS_CASES, reduce_power, step_energy)
from vts_control.core.friction import drive_friction, smooth_sign, smooth_sign_rates
from vts_control.core.inverse_dynamics import actuator_motion, actuator_torque
from vts_control.core.parameters import ModelParameters
from vts_control.core.trajectory import Multisine, SineComponent

MODEL = ModelParameters()
SINE_5 = Multisine.sine(math.radians(5), 1.6)
SINE_10 = Multisine.sine(math.radians(10), 1.6)
DUAL = Multisine((SineComponent(math.radians(10), 1.6), SineComponent(math.radians(5), 0.8)))


def test_ideal_system_nets_zero_over_a_period():
    for trajectory, k in ((SINE_10, 70.8), (SINE_10, 150.0), (DUAL, 56.0)):
        period = 1.25 if trajectory is DUAL else None
        net = energy_per_oscillation(trajectory, k, MODEL, 'ideal', 'net', period=period)
        absolute = energy_per_oscillation(trajectory, k, MODEL, 'ideal', 'abs', period=period)
        assert abs(net.energy) < 1e-9 * absolute.energy
        assert absolute.energy > 0


def test_figure_6_operating_points():
    # The paper: 0.47 J per oscillation detuned; the physical floor, eq. (7) with (3)-(4):
    # ~0.017 J at antiresonance (K_s = 70.8 N*m/rad) for 5 deg at 1.6 Hz with friction.
    detuned = energy_per_oscillation(SINE_5, 56.3, MODEL, 'friction').energy
    tuned = energy_per_oscillation(SINE_5, 70.8, MODEL, 'friction').energy
    assert detuned == pytest.approx(0.47, rel=0.02)
    assert tuned == pytest.approx(0.017, rel=0.05)


@pytest.mark.parametrize('case', list(LOSS_CASES))
@pytest.mark.parametrize('convention', ['abs', 'positive', 'net'])
def test_energy_does_not_depend_on_the_sample_count(case, convention):
    for trajectory in (SINE_10, DUAL):
        values = [energy_per_oscillation(trajectory, 70.8, MODEL, case, convention,
                                         period=1.25, samples_per_period=n).energy
                  for n in (512, 2048, 8192)]
        scale = energy_per_oscillation(trajectory, 70.8, MODEL, case, 'abs', period=1.25,
                                       samples_per_period=8192).energy
        assert abs(values[0] - values[2]) < 1e-4 * scale
        assert abs(values[1] - values[2]) < 1e-5 * scale


def test_conventions_are_consistent():
    for case in LOSS_CASES:
        e = {c: energy_per_oscillation(SINE_10, 56.3, MODEL, case, c).energy
             for c in ('abs', 'positive', 'net')}
        assert e['abs'] >= e['positive'] >= e['net'] - 1e-12
        assert e['positive'] == pytest.approx(0.5 * (e['abs'] + e['net']), rel=1e-9)
    power = np.array([-2.0, 1.0, 3.0])
    assert reduce_power(power, 'positive').tolist() == [0.0, 1.0, 3.0]


def test_step_energy_equals_a_slow_ramp_integrated_numerically():
    case = LOSS_CASES['friction']
    spring_before, stiffness = -3.0, 70.0
    step = -2 * MODEL.link_coulomb_friction / stiffness
    x = np.linspace(0.0, step, 200001)
    torque = spring_before + stiffness * x + MODEL.drive_coulomb_friction * np.sign(step)
    work = torque[:-1] * np.diff(x)
    closed = step_energy(spring_before, step, stiffness, MODEL, case, 'net')
    assert closed == pytest.approx(np.sum(work), rel=1e-4)
    assert step_energy(spring_before, step, stiffness, MODEL, case, 'abs') == pytest.approx(
        np.sum(np.abs(work)), rel=1e-4)
    # a linear integrand that changes sign
    assert integrate_linear(-1.0, 3.0, 2.0, 'abs') == pytest.approx(2.5)
    assert integrate_linear(-1.0, 3.0, 2.0, 'positive') == pytest.approx(2.25)


def _smoothed_energy(trajectory, stiffness, smoothing, convention, model, samples):
    """Compute the naive way: smooth sign() in eq. (3) with width `smoothing`, sample densely."""
    t = (np.arange(samples) + 0.5) / samples * trajectory.dominant_period
    link = trajectory.derivatives(t)
    sign = smooth_sign(link[1], smoothing)
    rates = smooth_sign_rates(link[1], link[2], link[3], smoothing)
    motion = actuator_motion(link, stiffness, model, sign, rates)
    torque = actuator_torque(motion, model)
    power = torque * motion.velocity
    return float(np.sum(reduce_power(power, convention)) * trajectory.dominant_period / samples)


def test_naive_smoothing_depends_on_its_width_but_the_step_method_does_not():
    exact = energy_per_oscillation(SINE_5, 70.8, MODEL, 'friction', 'abs').energy
    naive = [_smoothed_energy(SINE_5, 70.8, eps, 'abs', MODEL, 400000)
             for eps in (1e-2, 1e-3, 1e-4)]
    # the inertial work of a sharper step grows without bound
    assert naive[2] > 1.5 * naive[1] > 1.5 * naive[0] > exact


def test_naive_smoothing_converges_to_the_step_method_where_it_should():
    # Net work with rate-independent (pure Coulomb) drive friction: the inertial part of a
    # smoothed step nets to zero, so the smoothed energy tends to the closed-form value.
    model = replace(MODEL, drive_viscous_friction=0.0,
                    drive_stribeck_friction=MODEL.drive_coulomb_friction)
    exact = energy_per_oscillation(SINE_5, 60.0, model, 'friction', 'net').energy
    naive = [_smoothed_energy(SINE_5, 60.0, eps, 'net', model, 400000) for eps in (1e-2, 1e-3)]
    assert abs(naive[1] - exact) < abs(naive[0] - exact)
    assert naive[1] == pytest.approx(exact, rel=0.02)


def test_drive_friction_shape():
    assert float(drive_friction(1e-12, MODEL)) == pytest.approx(MODEL.drive_coulomb_friction)
    assert float(drive_friction(-1.0, MODEL)) == -float(drive_friction(1.0, MODEL))
    assert float(drive_friction(100.0, MODEL)) < 0.0  # the fit is not passive at high speed
