"""Figure 7: with the antiresonance held at 1.6 Hz, the drive does not move at 1.6 Hz."""

import math

import numpy as np
import pytest

from vts_control.core.link_control import LinkController, Measurement
from vts_control.core.parameters import ModelParameters, RodParameters
from vts_control.core.reference import Blend, Hold, Shifted
from vts_control.core.trajectory import Multisine, SineComponent
from vts_sim_node.plant import Plant, PlantConfig, PlantState
from vts_sim_node.sensors import EncoderConfig, Encoders

MODEL, ROD = ModelParameters(), RodParameters()
K_ANTI = MODEL.link_inertia * (2 * math.pi * 1.6) ** 2 - MODEL.gravity_stiffness


def amplitude_at(signal, frequency):
    t = np.arange(len(signal)) * 1e-3
    basis = np.column_stack([np.ones_like(t), np.cos(2 * math.pi * frequency * t),
                             np.sin(2 * math.pi * frequency * t)])
    c = np.linalg.lstsq(basis, signal, rcond=None)[0]
    return float(np.hypot(c[1], c[2]))


def closed_loop(trajectory, seconds=6.25):
    slider = ROD.torsional_rigidity / K_ANTI
    plant = Plant(PlantConfig(), PlantState(0.0, 0.0, slider))
    encoders, controller = Encoders(EncoderConfig(), 1e-3), LinkController(MODEL, ROD)
    reference = Blend(Hold(0.0), Shifted(trajectory, 0.0), 0.0, 1.0)
    link, drive = [], []
    for k in range(int(seconds * 1000)):
        s = plant.state
        p, v = encoders.measure(s.q_l, s.q_a, s.q_s)
        out = controller.command(reference.derivatives(k * 1e-3),
                                 Measurement(p[0], v[0], p[1], v[1], p[2], v[2]))
        hold = 2e4 * (slider - p[2]) - 500.0 * v[2]
        plant.step(plant.current_for_torque(out.torque), plant.current_for_force(hold), 10)
        link.append(plant.state.q_l)
        drive.append(plant.state.q_a)
    window = slice(int(1.25 * 1000), None)       # 5 s: whole periods of 0.8, 1.6, 2.4 Hz
    return np.array(link[window]), np.array(drive[window])


@pytest.mark.parametrize('second', [(5, 0.8), (5, 2.4), (10, 0.8), (10, 2.4)])
def test_figure_7_base_removed_from_the_drive_other_tone_passes(second):
    amplitude, frequency = second
    trajectory = Multisine((SineComponent(math.radians(10), 1.6),
                            SineComponent(math.radians(amplitude), frequency)))
    link, drive = closed_loop(trajectory)
    assert amplitude_at(drive, 1.6) <= 0.1 * amplitude_at(link, 1.6)
    # the other tone: the drive moves as eq. (5) says, a clear share of the link's motion
    assert amplitude_at(drive, frequency) >= 0.3 * amplitude_at(link, frequency)
