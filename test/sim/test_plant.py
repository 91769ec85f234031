"""Physics of the simulated plant: energy balance, free oscillation, end stops, encoders."""

import math

from hypothesis import given, settings, strategies as st
import pytest

from vts_control.core.natural_dynamics import antiresonance_frequency
from vts_control.core.parameters import ModelParameters
from vts_sim_node.plant import Plant, PlantState
from vts_sim_node.plant_config import PlantConfig
from vts_sim_node.sensors import EncoderConfig, Encoders

MODEL = ModelParameters()


def _balance(plant, start_energy):
    e = plant.state.energy
    supplied = e.electrical_drive + e.electrical_bearing
    spent = (e.copper + e.friction_link + e.friction_drive + e.friction_bearing + e.brake
             + e.end_stop + plant.stored_energy() - start_energy)
    return supplied, spent


def test_energy_balance_within_one_percent():
    plant = Plant(PlantConfig(), PlantState(q_l=0.05, q_a=0.0, q_s=0.15))
    start = plant.stored_energy()
    for k in range(4000):   # 4 s of a drive torque sine and a bearing move
        t = k * 1e-3
        torque = 15.0 * math.sin(2 * math.pi * 1.6 * t)
        force = 60.0 if t < 1.0 else (-60.0 if t < 2.0 else 0.0)
        plant.step(plant.current_for_torque(torque), plant.current_for_force(force), 10)
    supplied, spent = _balance(plant, start)
    assert supplied > 1.0
    assert spent == pytest.approx(supplied, rel=0.01)
    e = plant.state.energy
    assert e.friction_drive > 0 and e.friction_link > 0 and e.copper > 0


@pytest.mark.parametrize('bearing', [0.08, 0.2, 0.35])
def test_free_oscillation_with_the_drive_locked_is_at_antiresonance(bearing):
    plant = Plant(PlantConfig(), PlantState(q_l=math.radians(5), q_a=0.0, q_s=bearing))
    plant.state.brake = True
    crossings, previous = [], plant.state.q_l
    while plant.state.time < 4.0:   # the bearing is held by a PD, as its controller would
        hold = 2e4 * (bearing - plant.state.q_s) - 500.0 * plant.state.v_s
        plant.step(0.0, plant.current_for_force(hold), 1)
        q = plant.state.q_l
        if previous < 0.0 <= q:
            crossings.append(plant.state.time)
        previous = q
    period = (crossings[-1] - crossings[0]) / (len(crossings) - 1)
    expected = antiresonance_frequency(15.0 / bearing, MODEL) / (2 * math.pi)
    assert 1.0 / period == pytest.approx(expected, rel=0.01)
    assert abs(plant.state.q_a) == 0.0


def test_end_stops_hold_the_bearing():
    plant = Plant(PlantConfig(), PlantState(q_s=0.1))
    for _ in range(3000):
        plant.step(0.0, plant.current_for_force(-200.0), 10)
    assert plant.state.q_s == pytest.approx(0.04) and plant.state.end_stop == -1
    for _ in range(4000):
        plant.step(0.0, plant.current_for_force(200.0), 10)
    assert plant.state.q_s == pytest.approx(0.40) and plant.state.end_stop == 1


def test_encoder_quantisation_is_visible_at_the_configured_resolution():
    config = EncoderConfig(link_counts_per_rev=1024, drive_counts_per_rev=4096)
    encoders = Encoders(config, 1e-3)
    step = 2 * math.pi / 1024
    readings = {encoders.measure(0.001 * k * step, 0.0, 0.2)[0][0] for k in range(3000)}
    assert len(readings) == 4   # 0 .. 3 steps: 3000 * 0.001 steps
    for value in readings:
        assert value / step == pytest.approx(round(value / step), abs=1e-9)


def test_velocity_is_a_filtered_difference_of_the_positions():
    encoders = Encoders(EncoderConfig(), 1e-3)
    history = []
    for k in range(400):
        history.append(encoders.measure(0.5 * k * 1e-3, -0.2 * k * 1e-3, 0.2)[1])
    # quantisation ripples each sample; the filtered estimate is right on average
    link = [v[0] for v in history[200:]]
    drive = [v[1] for v in history[200:]]
    assert sum(link) / len(link) == pytest.approx(0.5, rel=0.01)
    assert sum(drive) / len(drive) == pytest.approx(-0.2, rel=0.01)
    assert max(abs(v + 0.2) for v in drive) < 0.05


@settings(max_examples=60, deadline=None)
@given(st.lists(st.tuples(st.floats(-1e6, 1e6), st.floats(-1e6, 1e6)), min_size=1,
                max_size=30))
def test_no_nan_under_any_command(commands):
    plant = Plant(PlantConfig(), PlantState(q_l=0.1))
    for drive, bearing in commands:
        plant.step(drive, bearing, 10)
        s = plant.state
        values = (s.q_l, s.v_l, s.q_a, s.v_a, s.q_s, s.v_s, s.i_a, s.i_s, s.u_a, s.u_s)
        assert all(math.isfinite(v) for v in values)
        assert 0.04 <= s.q_s <= 0.40
        assert abs(s.i_a) <= 20.0 + 1e-9 and abs(s.u_a) <= 48.0 + 1e-9
