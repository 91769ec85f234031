"""The entry window: the link velocity a start fits over its first states (pure Python)."""

import math

import numpy as np
import pytest
from vts_control.core.entry_window import ENTRY_TIME, EntryWindow, fitted_velocity
from vts_control.core.friction import link_friction
from vts_control.core.link_control import Measurement
from vts_control.core.motion_estimate import link_motion_estimate
from vts_control.core.parameters import ModelParameters, RodParameters
from vts_sim_node.sensors import EncoderConfig, Encoders

AMPLITUDE, OMEGA = math.radians(5.0), 2.0 * math.pi * 1.6


def test_the_slope_of_a_curved_line_is_exact():
    times = [0.001 * k for k in range(20)]
    positions = [0.1 + 0.5 * t + 3.0 * t * t + 4.0 * t ** 3 + 5.0 * t ** 4 for t in times]
    last = times[-1]
    velocity = 0.5 + 6.0 * last + 12.0 * last ** 2 + 20.0 * last ** 3
    acceleration, jerk, snap = 6.0 + 24.0 * last + 60.0 * last ** 2, 24.0 + 120.0 * last, 120.0
    assert fitted_velocity(times, positions, acceleration, jerk, snap) == pytest.approx(
        velocity, rel=1e-9)


def drive_angle(t, phase, model, stiffness):
    """Return the drive angle that makes the link move as the sine, by eq. (1)."""
    angle = phase + OMEGA * t
    q, v = AMPLITUDE * math.sin(angle), AMPLITUDE * OMEGA * math.cos(angle)
    torque = (-model.link_inertia * OMEGA ** 2 * q + model.gravity_stiffness * math.sin(q)
              + link_friction(v, model, 0.05))
    return q + torque / stiffness


def measure(phase, period, model, stiffness):
    """Feed a window the driver's states of a 5 deg, 1.6 Hz motion; return it and the truth."""
    encoders = Encoders(EncoderConfig(), period)
    bearing = RodParameters().torsional_rigidity / stiffness
    window, full, k = None, False, 0
    worst_single = 0.0
    while not full:
        t = period * k
        angle = phase + OMEGA * t
        q, v = AMPLITUDE * math.sin(angle), AMPLITUDE * OMEGA * math.cos(angle)
        drive = drive_angle(t, phase, model, stiffness)
        drive_velocity = (drive_angle(t + 1e-6, phase, model, stiffness) - drive) / 1e-6
        position, velocity = encoders.measure(q, drive, bearing)
        measured = Measurement(position[0], velocity[0], drive, drive_velocity, bearing, 0.0)
        if k > 2:
            worst_single = max(worst_single, abs(velocity[0] - v))
        if window is None:
            window = EntryWindow(t, measured)
        else:
            full = window.add(t, measured)
        k += 1
    return window, measured, v, worst_single


@pytest.mark.parametrize('phase', np.linspace(0.0, 2.0 * math.pi, 24, endpoint=False))
def test_the_fitted_velocity_averages_the_encoder_counts_away(phase):
    # the driver's velocity of a 5 deg, 1.6 Hz motion on the 2^16 link encoder: one count
    # per period is 0.096 rad/s, 11 % of the peak velocity; the window's slope is within 1 %
    model, rod = ModelParameters(), RodParameters()
    window, measured, v, worst_single = measure(phase, 1e-3, model, 70.8)
    assert len(window.times) == 20
    fitted = window.motion(model, rod)
    assert fitted[0] == measured.link
    assert abs(fitted[1] - v) < 0.01 * AMPLITUDE * OMEGA
    assert worst_single > 0.03 * AMPLITUDE * OMEGA       # what one state alone gives
    # the rest of the motion is eq. (1)'s, from the fitted velocity
    assert fitted[2:] == link_motion_estimate(measured._replace(link_velocity=fitted[1]),
                                              model, rod)[2:]


@pytest.mark.parametrize('phase', np.linspace(0.0, 2.0 * math.pi, 12, endpoint=False))
def test_a_slower_driver_fills_the_window_by_time(phase):
    # at 100 Hz the window is 3 states (20 ms), not 20 (190 ms: the curvature of eq. (1)
    # at the last state no longer describes the motion there, 23 % off)
    model, rod = ModelParameters(), RodParameters()
    window, _, v, _ = measure(phase, 0.01, model, 70.8)
    assert len(window.times) == 3
    assert abs(window.motion(model, rod)[1] - v) < 0.03 * AMPLITUDE * OMEGA


def test_the_window_is_full_after_its_time():
    state = Measurement(0.0, 0.0, 0.0, 0.0, 0.2, 0.0)
    window = EntryWindow(0.0, state)
    assert [window.add(1e-3 * k, state) for k in range(1, 21)] == [False] * 18 + [True] * 2
    assert ENTRY_TIME == pytest.approx(0.019)
