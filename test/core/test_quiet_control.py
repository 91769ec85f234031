"""
The observer-based link controller in closed loop on the true plant (pure Python, seeded).

The loop of ``bench/closed_loop.py``: ``vts_sim_node`` plant and default encoders, one period
of command latency (``CommandSchedule``), 5 deg at 1.6 Hz at antiresonance (70.8 N*m/rad).
"""

import math

from closed_loop import burst_gaps, controller_for, run, Scenario
import numpy as np
import pytest
from vts_control.core.gains import LinkControlGains
from vts_control.core.link_control import Measurement


def window(result, start, stop=math.inf):
    """Return (torque, error deg) of the series between two times."""
    t = np.array(result.series['t'])
    sel = (t >= start) & (t < stop)
    error = np.degrees(np.array(result.series['reference']) - np.array(result.series['link']))
    return np.array(result.series['torque'])[sel], error[sel]


@pytest.fixture(scope='module')
def nominal():
    return run(Scenario(seconds=9.0, settle=5.0), controller_for(LinkControlGains()))


def test_no_torque_chatter_at_antiresonance(nominal):
    # what is not the 1.6 Hz motion (5 harmonics fitted) is noise: 4.6 N*m rms before
    assert nominal.residual <= 0.5
    assert nominal.tracking <= 0.01
    assert nominal.mechanical <= 0.020 and nominal.electrical <= 0.45


def test_the_observer_converges_from_a_wrong_state_within_0_2_s():
    errors = []

    def probe(t, plant, controller):
        s, x = plant.state, controller.observer.state
        if abs(t - 3.0) < 1e-9:      # 2 mrad, 0.3 rad/s, 2 N*m wrong
            x = controller.observer.state = [x[0] + 2e-3, x[1] + 0.3, x[2] - 2e-3,
                                             x[3] - 0.3, x[4] + 0.5, x[5] - 2.0]
        spring = plant.stiffness() * ((x[2] - x[0]) - (s.q_a - s.q_l))
        errors.append((t, abs(x[1] - s.v_l), abs(x[3] - s.v_a), abs(spring)))

    run(Scenario(seconds=4.0, settle=1.0), controller_for(LinkControlGains()), probe=probe)
    errors = np.array(errors)
    before = errors[(errors[:, 0] >= 2.0) & (errors[:, 0] < 3.0), 1:].max(axis=0)
    wrong = errors[np.isclose(errors[:, 0], 3.0), 1:][0]
    after = errors[errors[:, 0] >= 3.2, 1:].max(axis=0)
    assert np.all(wrong > 20 * before)
    assert np.all(after <= 2.0 * before), (before, after)


def test_a_link_torque_step_is_rejected_and_the_error_returns():
    def step(t):
        return 0.2 if 4.0 <= t < 6.0 else 0.0

    result = run(Scenario(seconds=11.0, settle=2.0, disturbance=step),
                 controller_for(LinkControlGains()))
    _, before = window(result, 2.0, 4.0)
    _, during = window(result, 4.0, 6.0)
    _, late = window(result, 10.0)          # the adapted offset unlearns in ~1 s, rings ~3 s
    assert np.abs(during).max() < 0.5                    # bounded: 0.2 N*m, 15x tau_f,l
    assert np.abs(during[-500:]).max() < 0.6 * np.abs(during).max()   # integral action
    assert np.sqrt(np.mean(late ** 2)) < 3.0 * np.sqrt(np.mean(before ** 2)) + 0.005


@pytest.mark.parametrize('missing, margin', [(5, 1.03), (9, 1.03), (50, 1.05)])
def test_a_gap_gives_no_torque_above_the_steady_peak(nominal, missing, margin):
    result = run(Scenario(seconds=9.0, settle=5.0, gaps=((6.0, missing),), reenter=False),
                 controller_for(LinkControlGains()))
    steady, _ = window(nominal, 5.0)
    after, error = window(result, 6.0)
    # the steady peak varies by +-2 % from period to period (stick-slip of the drive); a
    # gap beyond gap_limit re-initialises the observer and resets the tone adaptation,
    # whose re-convergence over about a second adds up to 4 % (measured 3.2 %)
    assert np.abs(after).max() <= margin * np.abs(steady).max()
    assert (result.series['reentered'] != []) == (missing * 1e-3 > LinkControlGains().gap_limit)
    assert np.abs(error).max() < 0.1


@pytest.mark.parametrize('at', [6.31, 6.08])
def test_states_lost_in_bursts_cost_no_torque_and_no_tracking(nominal, at):
    # each gap beyond gap_limit re-enters; up to bridge_limit the observer keeps its
    # disturbances and the tones their corrections, and the reference re-enters with the
    # observer's velocities. Before, every such gap dropped both: 5.87x / 2.26x the steady
    # peak and 0.18 / 0.30 deg here (and 4.5 deg RMS in that real-time run). Measured
    # 1.19x / 1.06x, 0.067 / 0.088 deg
    result = run(Scenario(seconds=9.0, settle=5.0, gaps=burst_gaps(at)),
                 controller_for(LinkControlGains()))
    steady, _ = window(nominal, 5.0)
    after, error = window(result, at)
    assert len(result.series['reentered']) == 3
    assert np.abs(after).max() <= 1.3 * np.abs(steady).max()
    assert np.abs(error).max() < 0.15


@pytest.mark.parametrize('kill', [6.0, 6.3, 5.312])
@pytest.mark.parametrize('resend', [0.0, 1.0, 1.8])
def test_a_restarted_controller_resumes_with_no_torque_above_the_steady_peak(
        nominal, kill, resend):
    # a new process starts from the measured motion, fades it, and is given the multisine
    # back ``resend`` s later (how long vts up takes to see the new instance); it blends back
    # no faster than it faded. The bound: the steady peak's +-2 % scatter plus the tones'
    # re-convergence from zero in the new process. Kill at 5.312 s: a zero crossing where one
    # state's velocity was 6 % off (1.32x before the entry window). Measured 1.03-1.07x,
    # the start's error at most 0.06 deg
    back = kill + max(1.0, 3.0 * resend)        # the blend back ends: see ReferenceGenerator
    result = run(Scenario(seconds=back + 2.0, settle=5.0, restart=(kill, resend)),
                 controller_for(LinkControlGains()))
    steady, _ = window(nominal, 5.0)
    after, error = window(result, kill)
    assert np.abs(after).max() <= 1.10 * np.abs(steady).max()
    assert np.abs(error).max() < 0.1                   # deg: the start's fit of the motion
    assert np.abs(window(result, back + 1.0)[1]).max() < 0.05    # on the multisine again


def test_irregular_states_from_the_stamps_give_no_spike(nominal):
    rng = np.random.default_rng(1)
    gaps = tuple((float(t), int(rng.integers(1, 4))) for t in np.arange(5.3, 8.7, 0.05))
    result = run(Scenario(seconds=9.0, settle=5.0, gaps=gaps), controller_for(LinkControlGains()))
    assert result.series['reentered'] == []
    assert result.peak_torque <= 1.03 * nominal.peak_torque
    assert result.tracking <= 0.01


def test_a_non_finite_state_is_ignored():
    controller = controller_for(LinkControlGains())
    state = Measurement(0.0, 0.0, 0.0, 0.0, 0.2, 0.0, 0.0)

    def rest(t):
        return (0.0, 0.0, 0.0, 0.0, 0.0)

    good = controller.command(0.0, rest, state)
    assert controller.command(1e-3, rest, state._replace(link=math.nan)) == good
    assert controller.command(2e-3, rest, state._replace(bearing=0.0)) == good
    assert math.isfinite(controller.command(3e-3, rest, state).torque)


def test_the_damped_hold_stops_the_swing_within_its_torque_limit():
    class Faulted:
        def __init__(self):
            self.controller = controller_for(LinkControlGains())

        def set_harmonics(self, frequencies):
            self.controller.set_harmonics(frequencies)

        def command(self, t, reference, measured):
            if t < 4.0:
                return self.controller.command(t, reference, measured)
            return self.controller.hold(t, measured)

    result = run(Scenario(tones=((math.radians(10.0), 1.6),), seconds=8.0, settle=3.0),
                 Faulted())
    t, link = np.array(result.series['t']), np.degrees(result.series['link'])
    swing = np.ptp(link[(t >= 3.0) & (t < 4.0)])
    assert np.ptp(link[t >= 7.0]) < 0.05 * swing
    torque, _ = window(result, 4.0)
    assert np.abs(torque).max() <= LinkControlGains().fault_torque_limit


def test_the_gains_follow_the_stiffness_while_the_bearing_moves():
    # the stiffness controller moves the bearing from 56.3 to 70.8 N*m/rad (0.4 m/s)
    result = run(Scenario(stiffness=56.3, retune=(5.0, 70.8), seconds=10.0, settle=3.0),
                 controller_for(LinkControlGains()))
    stiffness = {round(t, 3): out.stiffness for t, out in result.series['output']}
    assert stiffness[4.9] == pytest.approx(56.3, rel=1e-3)
    assert stiffness[5.2] == pytest.approx(70.8, rel=0.02)     # the bearing PD overshoots 1 %
    _, moving = window(result, 5.0, 7.0)
    _, settled = window(result, 9.0)
    assert np.abs(moving).max() < 0.05 and np.sqrt(np.mean(settled ** 2)) < 0.005
    assert result.peak_torque < 12.0          # 10 N*m steady at 70.8, no spike


def test_a_state_within_bridge_limit_after_the_observer_was_cleared_starts_it_afresh():
    # a fault's hold clears the observer after gap_limit; a state that comes within
    # bridge_limit of the last one has no disturbances to keep (it raised TypeError)
    controller = controller_for(LinkControlGains())
    rest = Measurement(0.0, 0.0, 0.0, 0.0, 15.0 / 70.8, 0.0, 0.0)

    def still(t):
        return (0.0,) * 5
    for k in range(10):
        controller.command(k * 1e-3, still, rest)
    controller.hold(0.025, rest)
    assert not controller.observer.started
    out = controller.command(0.03, still, rest)
    assert out.reentered and controller.observer.started and out.torque == 0.0


FROM_REST = {'one tone': ((math.radians(5.0), 1.6),),
             'dual sine': ((math.radians(5.0), 1.6), (math.radians(2.5), 0.8)),
             '10 deg at 2 Hz': ((math.radians(10.0), 2.0),)}


@pytest.fixture(scope='module')
def from_rest():
    """Return the undisturbed blends from rest at K_s 56.3, by name."""
    return {name: run(Scenario(tones=tones, stiffness=56.3, seconds=2.0, settle=0.0),
                      controller_for(LinkControlGains())) for name, tones in FROM_REST.items()}


@pytest.mark.parametrize('name, at, missing', [
    ('one tone', 0.076, 15), ('dual sine', 0.076, 15), ('one tone', 0.2, 30),
    ('dual sine', 0.2, 30), ('one tone', 0.5, 30), ('10 deg at 2 Hz', 0.7, 30)])
def test_a_gap_in_a_blend_from_rest_keeps_the_link_on_it(from_rest, name, at, missing):
    # traced in real time beside a CPU hog: the re-entry stopped the measured motion with a
    # polynomial that ran the link to the 62 deg limit (offline before the fix: 45-201 deg,
    # 1.2-3.4x the torque peak). Later in a blend of one tone the tone fitted to the state
    # does not continue it either (1.74x; 10 deg at 2 Hz: the link swung to 35 deg)
    tones = FROM_REST[name]
    result = run(Scenario(tones=tones, stiffness=56.3, seconds=2.0, settle=0.0,
                          gaps=((at, missing),)), controller_for(LinkControlGains()))
    assert result.series['reentered'], 'the gap was not long enough to re-enter'
    amplitude = sum(a for a, _ in tones)
    assert np.max(np.abs(result.series['angle'])) <= amplitude + math.radians(0.1)
    assert result.peak_torque <= 1.05 * from_rest[name].peak_torque


@pytest.mark.parametrize('missing, at', [(50, 5.365), (60, 5.156), (60, 5.312), (100, 5.26)])
def test_a_gap_beyond_the_bridge_re_enters_with_spanned_velocities(nominal, missing, at):
    # the worst phases of 12 (bench/bench_restarts.py --events gap); re-entered from the
    # encoders' velocities they peaked at 1.27x, 1.44x, 1.33x and 2.27x the steady peak
    result = run(Scenario(seconds=at + 3.0, settle=4.5, gaps=((at, missing),), reenter=True),
                 controller_for(LinkControlGains()))
    steady, _ = window(nominal, 5.0)
    after, error = window(result, at)
    assert result.series['reentered'], 'the gap was not long enough to re-enter'
    assert np.abs(after).max() <= 1.2 * np.abs(steady).max()
    assert np.abs(error).max() < 0.15
