"""Stiffness schedule on synthetic references: the bearing axis of the plant, no link motion."""

from dataclasses import replace
import math

import numpy as np
import pytest
from tone_references import multisine, reference

from vts_control.core.move_cost import Decision, move_energy, MovePolicy, NominalBearingAxis
from vts_control.core.parameters import ModelParameters, RodParameters
from vts_control.core.preview import PlannedReference
from vts_control.core.stiffness_schedule import (BEARING_GAINS, ScheduleSettings,
                                                 StiffnessScheduler)
from vts_control.core.tone_estimation import Tone, ToneEstimate
from vts_control.core.tone_trackers import make_tracker
from vts_sim_node.plant import Plant, PlantState
from vts_sim_node.plant_config import BearingAxis, PlantConfig

MODEL, ROD = ModelParameters(), RodParameters()


def antiresonance(frequency):
    """K_s of eq. (2) for a frequency in Hz."""
    return MODEL.link_inertia * (2 * math.pi * frequency) ** 2 - MODEL.gravity_stiffness


def bearing_run(times, values, stiffness, preview=None, settings=ScheduleSettings()):
    """Tracker + scheduler + bearing PID on the plant's axis (drive braked, link at rest)."""
    plant = Plant(PlantConfig(), PlantState(0.0, 0.0, ROD.torsional_rigidity / stiffness))
    plant.state.brake = True
    tracker, scheduler = make_tracker('multires'), StiffnessScheduler(MODEL, ROD,
                                                                      settings=settings)
    out = np.empty(times.size)
    for k, t in enumerate(times):
        if preview is not None and abs(t - preview[0]) < 5e-4:
            scheduler.on_preview(preview[1], t)
        estimate = tracker.step(t, values[k])
        if estimate is not None:
            scheduler.on_estimate(estimate, t)
        force = scheduler.command(t, plant.state.q_s)[0]
        plant.step(0.0, plant.current_for_force(force), 10)
        out[k] = ROD.torsional_rigidity / plant.state.q_s
    return out


def settled(times, stiffness, target, after):
    """Time from ``after`` until K_s stays within 2 % of ``target`` (s)."""
    outside = np.nonzero((times >= after) & (np.abs(stiffness / target - 1) > 0.02))[0]
    return 0.0 if outside.size == 0 else float(times[outside[-1]] - after)


@pytest.mark.parametrize('f1, f2', [(2.0, 1.4), (1.6, 2.0), (1.4, 2.5)])
def test_frequency_steps_settle_within_two_periods_and_stay_between(f1, f2):
    times, values = reference([(0.0, multisine([(7, f1)])),
                               (7.0, multisine([(7, f2)], start=8.0))], 12.0)
    k1, k2 = antiresonance(f1), antiresonance(f2)
    stiffness = bearing_run(times, values, k1)
    assert settled(times, stiffness, k2, 9.0) <= 2.0 / f2           # after the blend-in
    late = stiffness[times >= 8.0]
    assert 0.98 * min(k1, k2) <= late.min() and late.max() <= 1.02 * max(k1, k2)
    # with the exact tones 1 s ahead: arrives when the new tone takes over (mid-blend),
    # and 0.3 s after the new motion starts with the bearing asked to be 0.2 s early
    plan = (7.0, PlannedReference(tones=((f2, math.radians(7)),), start=8.0, ramp=1.0))
    assert settled(times, bearing_run(times, values, k1, plan), k2, 8.0) <= 0.5 + 0.02
    early = bearing_run(times, values, k1, plan, ScheduleSettings(advance=0.2))
    assert settled(times, early, k2, 8.0) <= 0.3


def test_a_chirp_keeps_the_stiffness_within_3_percent_after_2_s():
    times = np.arange(0.0, 20.0, 1e-3)
    beta = 0.04
    sweep = np.clip(times - 4.0, 0.0, None)
    values = math.radians(7) * np.sin(2 * math.pi * (1.3 * times + 0.5 * beta * sweep ** 2))
    stiffness = bearing_run(times, values, antiresonance(1.3))
    late = times >= 6.0
    error = stiffness[late] / antiresonance(1.3 + beta * sweep[late]) - 1.0
    assert np.max(np.abs(error)) <= 0.03


def test_dual_sines_move_the_bearing_once():
    times, values = reference([(0.0, multisine([(5, 1.6)])),
                               (6.0, multisine([(5, 1.6), (2.5, 0.8)], start=6.0))], 12.0)
    stiffness = bearing_run(times, values, 56.3)                 # detuned: one move, to 70.8
    assert settled(times, stiffness, antiresonance(1.6), 0.0) <= 4.0
    after = stiffness[times >= 4.0]
    assert np.max(np.abs(after / antiresonance(1.6) - 1.0)) <= 0.005


def test_moves_that_do_not_pay_or_lie_within_the_noise_are_not_made():
    policy = MovePolicy(MODEL, ROD)
    k = antiresonance(1.6)
    assert policy.decide(Tone(1.6, math.radians(7), 0, 1), 0.97 * k, k).move
    tiny = policy.decide(Tone(1.6, math.radians(0.2), 0, 1), 0.97 * k, k)
    assert not tiny.move and 'does not pay' in tiny.reason
    noisy = policy.decide(Tone(1.6, math.radians(7), 0, 1), 0.99 * k, k, stiffness_sigma=0.5)
    assert not noisy.move and 'sigma' in noisy.reason
    # an estimate with no motion or too little confidence holds the target
    scheduler = StiffnessScheduler(MODEL, ROD)
    scheduler.command(0.0, ROD.torsional_rigidity / k)
    assert scheduler.on_estimate(ToneEstimate(None, 0.0, 'no motion', 'no_motion'), 0.0) is None
    low = ToneEstimate(Tone(2.0, 0.1, 0, 1), 0.1, 'ok')
    assert scheduler.on_estimate(low, 0.0) is None and scheduler.target is None


def test_the_move_cost_matches_the_plants_bearing_energy():
    true = BearingAxis()
    axis = NominalBearingAxis()
    assert axis.equivalent_mass == pytest.approx(true.equivalent_mass)
    assert axis.force_constant == pytest.approx(true.torque_constant * true.transmission)
    assert (axis.coulomb_friction, axis.viscous_friction, axis.resistance) == (
        true.coulomb_friction, true.viscous_friction, true.resistance)
    scheduler = StiffnessScheduler(MODEL, ROD)
    for start, end in ((0.3086, 0.0722), (0.2118, 0.1207), (0.2118, 0.2050)):
        plant = Plant(PlantConfig(), PlantState(0.0, 0.0, start))
        plant.state.brake = True
        scheduler.pid.reset(start)
        for _ in range(1500):
            force = scheduler.pid.update(end, plant.state.q_s)[0]
            plant.step(0.0, plant.current_for_force(force), 10)
        spent = plant.state.energy.electrical_bearing
        model = move_energy(end - start, axis, 0.4, 40.0, scheduler.pid.gains.acceleration_limit)
        assert model == pytest.approx(spent, rel=0.3), (start, end)


def test_each_move_is_news_once_and_a_hold_once_after_it():
    scheduler = StiffnessScheduler(MODEL, ROD)
    assert scheduler.news() is None
    move, hold = Decision(True, 2.0, 0.5, 'move to 70.8'), Decision(False, 0.1, 0.5, 'pays 0.1')
    told = []
    for decision in (move, move, hold, hold._replace(reason='pays 0.2'), move,
                     move._replace(reason='move to 75.0'), hold):
        scheduler.decision = decision
        told.append(scheduler.news())
    # the same move planned again after a hold is no news; a new move is, and after it a hold
    assert told == ['move to 70.8', None, 'pays 0.1', None, None, 'move to 75.0', 'pays 0.1']


@pytest.mark.parametrize('share', [0.0, 1.0])
def test_the_bearing_holds_its_stiffness_under_the_rods_push(share):
    # the drive braked at 0, the link swinging freely from 20 deg against 194.8 N*m/rad:
    # the rod pushes the bearing toward the soft end with up to 0.5 K_s twist^2 / q_s (50 N)
    # at twice the swing's frequency; the PID alone gives under it, the push fed forward not
    stiffness = 194.8
    plant = Plant(PlantConfig(), PlantState(math.radians(20.0), 0.0,
                                            ROD.torsional_rigidity / stiffness))
    plant.state.brake = True
    scheduler = StiffnessScheduler(MODEL, ROD, gains=replace(BEARING_GAINS,
                                                             push_feed_forward=share))
    held = []
    for k in range(2000):
        s = plant.state
        force = scheduler.command(k * 1e-3, s.q_s, twist=s.q_a - s.q_l)[0]
        plant.step(0.0, plant.current_for_force(force), 10)
        held.append(ROD.torsional_rigidity / plant.state.q_s)
    swing = np.ptp(held[500:]) / stiffness
    print(f'push fed forward {share}: K_s swings {100 * swing:.2f} % peak to peak')
    assert swing < 0.002 if share else swing > 0.01, swing


def test_with_a_calibration_every_length_and_stiffness_comes_from_its_table():
    # a rod 10 % stiffer than eq. (11) says: the present stiffness, the target, the bearing's
    # travel and the move's cost were half nominal, half table (the target alone was the table)
    from vts_control.core.calibration import Calibration
    lengths = (0.05, 0.1, 0.2, 0.3)
    table = Calibration(lengths, tuple(1.1 * ROD.torsional_rigidity / q for q in lengths))
    scheduler = StiffnessScheduler(MODEL, ROD, calibration=table)
    scheduler.command(0.0, 0.2)                        # holds where it is: 0.2 m
    assert scheduler.current_stiffness() == pytest.approx(1.1 * ROD.torsional_rigidity / 0.2)
    target = scheduler.target_for(Tone(2.0, math.radians(5.0), 0.0, 1.0))
    assert scheduler.map.stiffness(target.bearing_position) == pytest.approx(target.stiffness)
    assert scheduler.map.length(scheduler.current_stiffness()) == pytest.approx(0.2)
    # the move's cost is that of the table's travel, not eq. (11)'s
    policy = scheduler.policy
    travel = 0.2 - target.bearing_position
    assert policy.decide(Tone(2.0, math.radians(5.0), 0.0, 1.0), scheduler.current_stiffness(),
                         target.stiffness).cost == pytest.approx(move_energy(
                             -travel, policy.axis, policy.rate_limit, policy.loop_omega,
                             policy.acceleration_limit))
