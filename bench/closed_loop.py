"""
The closed loop without ROS, as the lock-step graph runs it: plant, encoders, latency, controller.

The true plant of ``vts_sim_node`` (physics step 1e-4 s, 10 sub-steps per 1 ms period), the
default encoders, the command latency of :class:`vts_sim_node.latency.CommandSchedule` (a
command computed from the state sampled at t_k takes effect at t_k + delay and is held), the
bearing held by a PD with the rod's push fed forward (as the stiffness controller's PID), and
the link controller called with the state's stamp. Figures per oscillation come from the
plant's ledger at the physics step (abs convention).

Used by the benchmarks and by ``test/core`` (pure Python, deterministic); the scenario and
its figures are :mod:`loop_scenario`'s.
"""

import math
import time

from loop_scenario import (  # noqa: F401  (the benchmarks' and tests' import)
    burst_gaps, BURSTS, PERIOD, PHYSICS_STEP, Result, Scenario)
import numpy as np
from restarted import Restarted
from vts_control.analysis.harmonics import harmonic_residual
from vts_control.core.energy_map import compute_energy_map
from vts_control.core.entry_pieces import stop_weights
from vts_control.core.link_control import LinkController, Measurement
from vts_control.core.motion_estimate import link_motion_estimate
from vts_control.core.parameters import ModelParameters, RodParameters
from vts_control.core.reference import Blend, Hold, Shifted
from vts_control.core.reference_generator import ReferenceGenerator, REJOIN_ACCELERATION
from vts_control.core.rod import rod_push
from vts_control.core.stiffness_control import unheld_push
from vts_control.core.stiffness_schedule import BEARING_GAINS
from vts_control.core.trajectory import Multisine, SineComponent
from vts_control.core.trajectory_commands import MultisineCommand
from vts_sim_node.latency import CommandSchedule
from vts_sim_node.plant import Plant, PlantState
from vts_sim_node.plant_config import PlantConfig
from vts_sim_node.sensors import Encoders

BEARING_FRICTION = BEARING_GAINS.coulomb    # N: what the bearing's static friction holds
RIGIDITY = RodParameters().torsional_rigidity    # G I_t (N*m^2) of the default rod
LEDGER = ('mechanical_drive_abs', 'electrical_drive_abs', 'copper_drive')


def plant_model(mismatch):
    """Return the true plant's mechanics: Table 1 with I_l, m_l and friction scaled."""
    f = 1.0 + mismatch
    return ModelParameters().scaled(link_inertia=f, link_mass=f, link_coulomb_friction=f,
                                    drive_coulomb_friction=f, drive_stribeck_friction=f)


def multisine_for(scenario):
    """Return the scenario's :class:`Multisine` (zero phases)."""
    return Multisine(tuple(SineComponent(a, f) for a, f in scenario.tones))


def reference_for(scenario, piece=False):
    """Return the blended multisine reference (a callable t -> q..q^(4), or the piece)."""
    reference = Blend(Hold(0.0), Shifted(multisine_for(scenario), 0.0), 0.0, scenario.ramp)
    return reference if piece else reference.derivatives


def reentered_reference(scenario, motion, t, bearing):
    """
    Re-enter after a gap as the node does: from ``motion`` (``LinkController.entry_motion``).

    :meth:`ReferenceGenerator.reenter` rejoins the *same* multisine, phase continuous, if
    the link is still on it, or blends back into it from the harmonic motion that matches
    the measurement (or a braking polynomial).
    """
    generator = ReferenceGenerator(scenario.ramp, REJOIN_ACCELERATION * scenario.rejoin)
    generator.start((0.0,) * 5, 0.0)
    generator.apply(MultisineCommand(multisine_for(scenario), 0.0, scenario.ramp, None), 0.0)
    generator.reenter(motion, t, stop_weights(ModelParameters(), RodParameters(),
                                              RIGIDITY / bearing))
    return generator.derivatives


def resend(controller, scenario, t):
    """Give a restarted controller its multisine back (as ``vts up`` does) at ``t``."""
    controller.apply(MultisineCommand(multisine_for(scenario), 0.0, scenario.ramp, None), t)
    controller.set_harmonics([f for _, f in scenario.tones])


def bearing_hold(target, position, velocity):
    """
    Return the stand-in bearing PD's force (N) toward ``target`` (m).

    ``position``, ``velocity``: the measured (link, drive, bearing); the rod's push is fed
    forward beyond what the static friction holds, as the stiffness controller's PID does.
    """
    push = rod_push(RIGIDITY, position[1] - position[0], position[2])
    return (2e4 * (target - position[2]) - 500.0 * velocity[2]
            - unheld_push(push, BEARING_FRICTION))


def periods_in(spans):
    """Return the set of period indices of ((start s, count), ...)."""
    return {k for start, count in spans
            for k in range(int(round(start / PERIOD)), int(round(start / PERIOD)) + count)}


def run(scenario, controller, harmonics=True, probe=None):
    """
    Run ``scenario`` against ``controller`` (a LinkController-like object).

    ``scenario.restart = (T, d)``: at T the controller is replaced by a new process's
    (:class:`Restarted`), which gets the multisine back d later (:func:`resend`).
    ``probe(t, plant, controller)``, when given, is called after each command (tests).
    ``scenario.stalls``: the controller's process is stopped for that many periods while the
    states queue up (no gap in the stamps), then answers the backlog ``catch_up`` states per
    period; each late command takes effect at the tick after it was computed, as real time
    latches it (the plant holds the last command meanwhile, up to ``scenario.watchdog``;
    beyond it the drive's current is zero, as the simulator's watchdog makes it).
    """
    rod = RodParameters()
    bearing = rod.torsional_rigidity / scenario.stiffness
    plant = Plant(PlantConfig(model=plant_model(scenario.mismatch),
                              physics_step=scenario.physics_step),
                  PlantState(scenario.start[0], scenario.start[0], bearing))
    plant.state.v_l = scenario.start[1]
    substeps = int(round(PERIOD / scenario.physics_step))
    encoders = Encoders(scenario.encoders, PERIOD)
    schedule = CommandSchedule(0.0)
    reference = reference_for(scenario)
    if harmonics and hasattr(controller, 'set_harmonics'):
        controller.set_harmonics([f for _, f in scenario.tones])
    missing, stalled = periods_in(scenario.gaps), periods_in(scenario.stalls)
    backlog = []                     # (k, measured) of the states not answered yet
    truth, drive = {}, {}            # the plant's q_l, q_a at each state
    steps = int(round(scenario.seconds / PERIOD))
    first = int(round(scenario.settle / PERIOD))
    restart_step, resend_at = (int(round(scenario.restart[0] / PERIOD)),
                               sum(scenario.restart)) if scenario.restart else (-1, math.inf)
    periods = (scenario.seconds - scenario.settle) * scenario.dominant
    out = {name: [] for name in ('t', 'torque', 'link', 'reference', 'angle', 'drive',
                                 'reentered', 'output', 'measured')}
    result = Result()
    ledger0 = None
    fed = 0.0                        # when the drive's watchdog was last fed (s)
    inertia = plant.config.model.link_inertia
    for k in range(steps):
        t = k * PERIOD
        s = plant.state
        position, velocity = encoders.measure(s.q_l, s.q_a, s.q_s)
        truth[k], drive[k] = s.q_l, s.q_a
        if k == first:
            ledger0 = [getattr(s.energy, name) for name in LEDGER]
        if k not in missing:
            backlog.append((k, Measurement(position[0], velocity[0], position[1], velocity[1],
                                           position[2], velocity[2], plant.drive_torque())))
        answers = 0 if k in stalled else (len(backlog) if len(backlog) <= 1
                                          else scenario.catch_up)
        for j, measured in backlog[:answers]:
            tj = j * PERIOD
            if j == restart_step:
                controller = Restarted(controller, scenario.ramp, measured, tj,
                                       REJOIN_ACCELERATION * scenario.rejoin)
                reference = controller.derivatives
            if tj >= resend_at:
                resend(controller, scenario, tj)
                resend_at = math.inf
            motion = None                # the node re-enters from it before the command
            last = getattr(controller, 'time', None)     # the last state it answered
            if last is not None and tj - last > controller.gains.gap_limit + 1e-9:
                motion = controller.entry_motion(tj, measured)
            begin = time.perf_counter()
            command = controller.command(tj, reference, measured)
            result.times.append(time.perf_counter() - begin)
            late = j < k             # latched at the next tick after it was computed
            schedule.push(max(tj + scenario.delay, t + PERIOD) if late else tj + scenario.delay,
                          command.torque)
            fed = t
            if getattr(command, 'reentered', False):
                out['reentered'].append(tj)
                if scenario.reenter:
                    if motion is None:
                        motion = link_motion_estimate(measured, ModelParameters(),
                                                      RodParameters())
                    reference = reentered_reference(scenario, motion, tj, measured.bearing)
            out['output'].append((tj, command))
            out['measured'].append(measured)
            if probe is not None:
                probe(tj, plant, controller)
            if j >= first:
                out['t'].append(tj)
                out['torque'].append(command.torque)
                out['link'].append(truth[j])
                out['reference'].append(reference(tj)[0])
                out['drive'].append(drive[j])
        del backlog[:answers]
        if scenario.disturbance is not None:
            s.v_l += scenario.disturbance(t) * PERIOD / inertia
        if scenario.retune is not None and t >= scenario.retune[0]:    # 0.4 m/s, as the PID
            target = rod.torsional_rigidity / scenario.retune[1]
            bearing += max(-4e-4, min(4e-4, target - bearing))
        hold = bearing_hold(bearing, position, velocity)
        fresh = scenario.watchdog is None or t - fed <= scenario.watchdog + 1e-12
        for count, torque in schedule.runs(t, substeps, scenario.physics_step):
            plant.step(plant.current_for_torque(torque) if fresh else 0.0,
                       plant.current_for_force(hold), count)
        out['angle'].append(plant.state.q_l)
    energy = [(getattr(plant.state.energy, n) - e0) / periods for n, e0 in zip(LEDGER, ledger0)]
    result.mechanical, result.electrical, result.copper = energy
    result.series = out
    summarise(result, scenario.fundamental)
    return result


def summarise(result, fundamental):
    """Fill the torque residual, the tracking RMS and the torque peak from the series."""
    s = result.series
    t, torque = np.array(s['t']), np.array(s['torque'])
    result.residual = float(np.sqrt(np.mean(harmonic_residual(t, torque, fundamental, 5) ** 2)))
    error = np.degrees(np.array(s['reference']) - np.array(s['link']))
    result.tracking = float(np.sqrt(np.mean(error ** 2)))
    result.peak_torque = float(np.max(np.abs(torque)))


def floor(model, stiffness, tone):
    """Return the inverse-dynamics (mechanical, electrical) energy of eqs. (5)-(10), one tone."""
    amplitude, frequency = tone
    result = compute_energy_map(model, np.array([stiffness]), np.array([frequency]),
                                amplitude, cases=('friction', 'all'))
    return float(result.energy['friction'][0, 0]), float(result.energy['all'][0, 0])


def controller_for(gains, delay=PERIOD, model=ModelParameters()):
    """Return a :class:`LinkController` with the nominal model and the default rod."""
    return LinkController(model, RodParameters(), gains, delay=delay)
