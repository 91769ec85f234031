"""Stiffness targets (eq. (2), the rod's range, loss-aware) and the bearing PID."""

import math

import pytest

from vts_control.core.parameters import ModelParameters, RodParameters
from vts_control.core.rod import rod_push
from vts_control.core.stiffness_control import (BearingPid, PidGains, profile_time,
                                                stiffness_target, unheld_push)
from vts_control.core.tone_estimation import Tone

MODEL, ROD = ModelParameters(), RodParameters()


def tone(frequency, amplitude_deg=10.0):
    return Tone(frequency, math.radians(amplitude_deg), 0.0, 1.0)


def test_antiresonance_target_and_its_limits():
    target = stiffness_target(tone(1.6), MODEL, ROD)
    assert target.stiffness == pytest.approx(70.8, abs=0.05) and target.saturation == ''
    assert target.bearing_position == pytest.approx(15.0 / target.stiffness)
    low = stiffness_target(tone(0.5), MODEL, ROD)
    assert low.saturation == 'below_antiresonance_band' and low.stiffness == 37.5
    assert stiffness_target(tone(1.0), MODEL, ROD).saturation == 'soft_end'
    high = stiffness_target(tone(3.5), MODEL, ROD)
    assert high.saturation == 'stiff_end' and high.stiffness == 375.0


def test_loss_aware_target_leaves_antiresonance_above_2_hz():
    for f, ratio in ((1.6, (0.97, 1.03)), (2.5, (0.7, 0.9)), (3.0, (0.55, 0.75))):
        k = stiffness_target(tone(f), MODEL, ROD, 'loss_aware').stiffness
        k_anti = MODEL.link_inertia * (2 * math.pi * f) ** 2 - MODEL.gravity_stiffness
        assert ratio[0] <= k / k_anti <= ratio[1], f


def test_pid_rate_limit_antiwindup_and_output_limit():
    pid = BearingPid(PidGains(rate_limit=0.1), 1e-3)
    pid.reset(0.2)
    force, saturated = pid.update(0.3, 0.2)
    assert pid.setpoint == pytest.approx(0.2001)        # 0.1 m/s * 1 ms
    for _ in range(2000):                              # a stuck bearing: the output saturates
        force, saturated = pid.update(0.3, 0.2)
    assert saturated and force == pytest.approx(PidGains().output_limit)
    integral = pid.integral
    for _ in range(1000):
        pid.update(0.3, 0.2)
    assert pid.integral == integral                    # no wind-up while saturated


@pytest.mark.parametrize('acceleration', [0.0, 6.0, 10.0])
@pytest.mark.parametrize('distance', [0.002, 0.0546, -0.12])
def test_profile_time_is_when_the_setpoint_arrives(distance, acceleration):
    # the preview starts a move this long before it must arrive
    pid, dt = BearingPid(PidGains(acceleration_limit=acceleration)), 1e-4
    pid.reset(0.0)
    steps = 0
    while pid.setpoint != distance:
        pid.advance(distance, dt)
        steps += 1
    # within 3 ms: the sampled profile turns to braking a little before the continuous one
    assert steps * dt == pytest.approx(profile_time(distance, 0.4, acceleration), abs=3e-3)


def test_invalid_calibration_tables_are_refused(tmp_path):
    from vts_control.core.calibration import load_calibration
    from vts_control.core.errors import ConfigFileError
    cases = {
        'few': 'calibration: {points: [{bearing_position: 0.1, stiffness: 150}, '
               '{bearing_position: 0.2, stiffness: 75}]}',
        'monotonic': 'calibration: {points: [{bearing_position: 0.1, stiffness: 150}, '
                     '{bearing_position: 0.2, stiffness: 160}, '
                     '{bearing_position: 0.3, stiffness: 50}]}',
        'units': 'calibration: {units: {bearing_position: mm, stiffness: N*m/rad}, points: '
                 '[{bearing_position: 100, stiffness: 150}, '
                 '{bearing_position: 200, stiffness: 75}, '
                 '{bearing_position: 300, stiffness: 50}]}',
        'shape': 'points: []',
    }
    needles = {'few': 'at least 3', 'monotonic': 'decrease', 'units': 'units',
               'shape': 'not a calibration table'}
    for name, text in cases.items():
        path = tmp_path / f'{name}.yaml'
        path.write_text(text)
        with pytest.raises(ConfigFileError, match=needles[name]):
            load_calibration(path)


def test_the_rods_push_is_minus_the_spring_energys_slope():
    # E = G I_t twist^2 / (2 q_s), eq. (11): the push is -dE/dq_s, toward the soft end
    def energy(q_s):
        return ROD.torsional_rigidity * 0.3 ** 2 / (2.0 * q_s)
    q_s, h = 0.08, 1e-7
    slope = (energy(q_s + h) - energy(q_s - h)) / (2.0 * h)
    assert rod_push(ROD.torsional_rigidity, 0.3, q_s) == pytest.approx(-slope, rel=1e-6)
    assert rod_push(ROD.torsional_rigidity, -0.3, q_s) == rod_push(ROD.torsional_rigidity, 0.3,
                                                                   q_s) > 0.0


def test_the_pid_cancels_its_share_of_the_push():
    plain, fed = (BearingPid(PidGains(push_feed_forward=share, coulomb=5.0))
                  for share in (0.0, 0.5))
    for pid in (plain, fed):
        pid.reset(0.1)
    assert plain.update(0.1, 0.1, push=45.0)[0] == 0.0
    assert fed.update(0.1, 0.1, push=45.0)[0] == pytest.approx(-20.0)   # 0.5 (45 - 5)


def test_a_push_the_static_friction_holds_is_not_fed_forward():
    assert unheld_push(3.0, 5.0) == 0.0 and unheld_push(-5.0, 5.0) == 0.0
    assert unheld_push(97.0, 5.0) == 92.0 and unheld_push(-7.5, 5.0) == -2.5
