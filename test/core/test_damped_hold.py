"""The damped hold on the true plant (offline): it brings a swinging link to rest, also late."""

import collections
import math

import numpy as np
import pytest
from vts_control.core.damped_hold import DampedHold
from vts_control.core.gains import LinkControlGains
from vts_control.core.measurement import Measurement
from vts_control.core.parameters import ModelParameters, RodParameters
from vts_sim_node.plant import Plant, PlantState
from vts_sim_node.plant_config import PlantConfig

ROD = RodParameters()


def hold_from_a_swing(stiffness, delay_steps, seconds=6.0):
    """Hold from 15 deg at 2 rad/s, each torque ``delay_steps`` ms late; (link, drive, hold)."""
    plant = Plant(PlantConfig(), PlantState(math.radians(15.0), 0.0,
                                            ROD.torsional_rigidity / stiffness))
    plant.state.v_l = 2.0
    hold = DampedHold(ModelParameters(), ROD, LinkControlGains())
    queue = collections.deque([0.0] * delay_steps)
    link, drive = [], []
    for _ in range(int(seconds * 1e3)):
        s = plant.state
        queue.append(hold.torque(Measurement(s.q_l, s.v_l, s.q_a, s.v_a, s.q_s, s.v_s,
                                             plant.drive_torque()))[0])
        bearing = 2e4 * (ROD.torsional_rigidity / stiffness - s.q_s) - 500.0 * s.v_s
        plant.step(plant.current_for_torque(queue.popleft()), plant.current_for_force(bearing),
                   10)
        link.append(s.q_l)
        drive.append(s.q_a)
    return np.degrees(link), np.degrees(drive), hold


@pytest.mark.parametrize('stiffness', [40.0, 70.8, 375.0])
@pytest.mark.parametrize('delay_steps', [1, 20])
def test_a_swinging_link_comes_to_rest_also_with_commands_20_ms_late(stiffness, delay_steps):
    # the hold before 2026-12-22 (spring cancelled, 10 Hz) whirled here at its torque limit
    # with 20 ms: link 38 deg, drive 50 deg peak to peak at 70.8 N*m/rad after 5 s
    link, drive, hold = hold_from_a_swing(stiffness, delay_steps)
    assert np.ptp(link[-1000:]) < 0.5 and np.ptp(drive[-1000:]) < 0.5, (
        np.ptp(link[-1000:]), np.ptp(drive[-1000:]))
    assert np.max(np.abs(link)) < 30.0
    assert hold.softness == 1.0 and hold.take_news() == ''       # within its design


@pytest.mark.parametrize('stiffness', [40.0, 150.0, 375.0])
def test_a_hold_whirling_under_40_ms_late_commands_softens_and_calms(stiffness):
    # 5 Hz whirls here (at 150 N*m/rad: link 30 deg peak to peak at its torque limit)
    link, drive, hold = hold_from_a_swing(stiffness, 40, seconds=8.0)
    assert hold.softness < 1.0 and 'softened to 2.5 Hz' in hold.take_news()
    assert hold.take_news() == ''                                  # said once
    assert np.ptp(link[-1000:]) < 2.5 and np.ptp(drive[-1000:]) < 0.5, (
        np.ptp(link[-1000:]), np.ptp(drive[-1000:]))
    assert np.max(np.abs(link)) < 30.0
