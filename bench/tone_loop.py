"""
Closed loop without ROS for the tone-tracking benchmark: plant, link control, tracker, bearing.

One 1 ms step as the node graph does it: the encoders of ``vts_sim_node`` measure the true
plant, the link controller's control law answers the reference of the core's reference
generator (:func:`link_torque`, the one place that knows the control law's call), the
tracker gets the stamped reference (optionally with dropped states), the scheduler of
``vts_control.core.stiffness_schedule`` turns tones (or a preview) into the bearing force.
Commands act over the period that follows the state they answer (as in the benches of the
link controller). Energies: the plant's abs-convention drive energy (eq. (7)).
"""

import math
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))

from closed_loop import bearing_hold  # noqa: E402
import numpy as np  # noqa: E402
from vts_control.core.errors import PreviewError  # noqa: E402
from vts_control.core.friction import drive_friction  # noqa: E402
from vts_control.core.link_control import LinkController, Measurement  # noqa: E402
from vts_control.core.parameters import ModelParameters, RodParameters  # noqa: E402
from vts_control.core.preview import PlannedReference  # noqa: E402
from vts_control.core.reference_generator import ReferenceGenerator  # noqa: E402
from vts_control.core.sampled_trajectory import parse_sampled  # noqa: E402
from vts_control.core.stiffness_schedule import StiffnessScheduler  # noqa: E402
from vts_control.core.tone_blend import blend_shape  # noqa: E402
from vts_control.core.tone_estimation import Tone  # noqa: E402
from vts_control.core.tone_trackers import make_tracker  # noqa: E402
from vts_control.core.trajectory_commands import (  # noqa: E402
    MultisineCommand, parse_multisine)
from vts_sim_node.plant import Plant, PlantState  # noqa: E402
from vts_sim_node.plant_config import PlantConfig  # noqa: E402
from vts_sim_node.sensors import EncoderConfig, Encoders  # noqa: E402

MODEL, ROD = ModelParameters(), RodParameters()
PERIOD = 1e-3


def antiresonance(frequency):
    """K_s (N*m/rad) of eq. (2) for a frequency in Hz."""
    return MODEL.link_inertia * (2.0 * math.pi * frequency) ** 2 - MODEL.gravity_stiffness


def link_torque(controller, t, reference, measured):
    """Return the torque of the link control law for the state at ``t`` (reference: t -> q)."""
    return controller.command(t, reference, measured).torque


def multisine(tones, start=None, ramp=1.0):
    """Return a multisine document: ``tones`` = ((amplitude deg, frequency Hz), ...)."""
    components = ', '.join(f'{{amplitude_deg: {a}, frequency: {f}}}' for a, f in tones)
    return f'components: [{components}]\nramp: {ramp}\n' + (
        f'start: {start}\n' if start is not None else '')


def chirp_command(amplitude_deg, f0, f1, duration, lead=4.0, rate=100.0, fade=1.0):
    """
    Return a sampled trajectory: ``lead`` s at f0, then a chirp to f1 Hz over ``duration``.

    Its amplitude grows over the first ``fade`` s and fades over the last (the spline
    starts and ends at rest). Return (command, instantaneous frequency function).
    """
    total = lead + duration + fade
    t = np.arange(int(total * rate) + 1) / rate
    beta = (f1 - f0) / duration
    sweep = np.clip(t - lead, 0.0, None)
    envelope = blend_shape(t, 0.0, fade) * (1.0 - blend_shape(t, total - fade, fade))
    q = math.radians(amplitude_deg) * envelope * np.sin(
        2.0 * math.pi * (f0 * t + 0.5 * beta * sweep ** 2))

    def frequency(time):
        return f0 + beta * np.clip(np.asarray(time) - lead, 0.0, duration)
    return parse_sampled(['link'], t.tolist(), q.tolist()), frequency


def plan_of(generator, command, now, horizon=3.0, rate=100.0, exact=True, lookback=1.0):
    """Return the preview a link controller would publish after accepting ``command``."""
    if exact and isinstance(command, MultisineCommand):
        ms = command.multisine
        start = now if command.start is None else max(command.start, now)
        return PlannedReference(tones=tuple((c.frequency, c.amplitude) for c in ms.components),
                                start=start, ramp=command.ramp)
    times = now - lookback + np.arange(int((horizon + lookback) * rate) + 1) / rate
    positions = [generator.piece.derivatives(float(t))[0] for t in times]
    return PlannedReference(times=tuple(times), positions=tuple(positions))


class Loop:
    """The closed loop; :meth:`run` plays timed events and records what the bench needs."""

    def __init__(self, method='multires', stiffness=70.8, preview=None, drops=None,
                 adapt_from=0.0, scheduler=None):
        """``preview``: None, 'tones' or 'points'; ``drops``: a set of dropped step numbers."""
        self.plant = Plant(PlantConfig(), PlantState(0.0, 0.0, ROD.torsional_rigidity
                                                     / stiffness))
        self.encoders = Encoders(EncoderConfig(), PERIOD)
        self.controller = LinkController(MODEL, ROD, delay=0.0)   # this loop applies at once
        self.generator = ReferenceGenerator()
        self.tracker = make_tracker(method)
        self.scheduler = scheduler or StiffnessScheduler(MODEL, ROD)
        self.preview, self.drops, self.adapt_from = preview, drops or set(), adapt_from
        self.hold = ROD.torsional_rigidity / stiffness
        self.estimates = []
        self.refused = []

    def offer(self, plan, now):
        """Give the scheduler a preview; a refused one is counted (the node logs it)."""
        try:
            self.scheduler.on_preview(plan, now)
        except PreviewError as error:
            self.refused.append((now, str(error)))

    def run(self, events, duration, refresh=0.5):
        """Play ``events`` [(time s, document or command)]; return the recorded arrays."""
        plant, scheduler = self.plant, self.scheduler
        events = sorted(events, key=lambda e: e[0])
        steps = int(round(duration / PERIOD))
        times, bearing, energy = np.empty(steps), np.empty(steps), np.empty(steps)
        last_plan, committed, moves = -math.inf, None, []
        for k in range(steps):
            t = k * PERIOD
            s = plant.state
            position, velocity = self.encoders.measure(s.q_l, s.q_a, s.q_s)
            if not self.generator.started:
                self.generator.start((0.0, 0.0, 0.0, 0.0, 0.0), t)
            while events and events[0][0] <= t + 1e-9:
                command = events.pop(0)[1]
                command = parse_multisine(command) if isinstance(command, str) else command
                self.generator.apply(command, t)
                if self.preview:
                    self.offer(plan_of(self.generator, command, t,
                                       exact=self.preview == 'tones'), t)
                    last_plan = t
            if self.preview == 'points' and t - last_plan >= refresh:
                self.offer(plan_of(self.generator, None, t, exact=False), t)
                last_plan = t
            reference = self.generator.derivatives(t)
            torque = link_torque(self.controller, t, self.generator.derivatives, Measurement(
                position[0], velocity[0], position[1], velocity[1], position[2], velocity[2],
                plant.drive_torque()))
            if k not in self.drops:
                estimate = self.tracker.step(t, reference[0])
                if estimate is not None:
                    self.estimates.append((t, estimate))
                    if t >= self.adapt_from:
                        scheduler.on_estimate(estimate, t)
            if t >= self.adapt_from:
                force = scheduler.command(t, position[2], twist=position[1] - position[0])[0]
            else:
                force = bearing_hold(self.hold, position, velocity)
            if scheduler.target is not committed:
                committed = scheduler.target
                moves.append((t, committed.stiffness))
            times[k], bearing[k], energy[k] = t, s.q_s, s.energy.mechanical_drive_abs
            plant.step(plant.current_for_torque(torque), plant.current_for_force(force), 10)
        return {'t': times, 'stiffness': ROD.torsional_rigidity / bearing, 'bearing': bearing,
                'energy': energy, 'estimates': self.estimates, 'moves': moves}


class OracleScheduler(StiffnessScheduler):
    """A scheduler told the true instantaneous frequency: the best a schedule can do."""

    def __init__(self, frequency, amplitude):
        """``frequency(t)`` in Hz, ``amplitude`` in rad."""
        super().__init__(MODEL, ROD)
        self.frequency, self.amplitude = frequency, amplitude

    def setpoint(self, now):
        """Return the bearing position of the antiresonance of the true frequency at ``now``."""
        self.target = self.target_for(Tone(float(self.frequency(now)), self.amplitude,
                                           math.nan, 1.0))
        return self.target.bearing_position


def energy_per_oscillation(run, start, end, frequency):
    """Mean abs drive energy per oscillation (J) over [start, end) s at ``frequency`` Hz."""
    t, e = run['t'], run['energy']
    i, j = np.searchsorted(t, [start, end])
    return float((e[j - 1] - e[i]) / ((t[j - 1] - t[i]) * frequency))


def sweep_floor_ratio(amplitude_deg, frequency, sweep_rate, step=1e-4):
    """
    Return the inverse-dynamics energy of a sweep over that of a held tone, both at K_a.

    Eqs. (5), (6) with the stiffness at the instantaneous antiresonance K_a(f(t)) (the drive
    at rest for a held tone), for ``sweep_rate`` Hz/s through ``frequency`` against 0 Hz/s:
    abs drive energy over the two seconds around it (numerical derivatives; the link's
    Coulomb friction smoothed over 0.05 rad/s). A sweep's quadrature acceleration
    (A 2 pi sweep_rate cos phi) must come from a moving drive against the spring torque,
    so no schedule of K_s makes a sweep as cheap as a held tone.
    """
    tau = np.arange(-3.0, 3.0, step)
    inside = np.abs(tau) < 1.0
    energies = []
    for rate in (sweep_rate, 0.0):
        q = math.radians(amplitude_deg) * np.sin(
            2.0 * math.pi * (frequency * tau + 0.5 * rate * tau ** 2))
        stiffness = antiresonance(frequency + rate * tau)
        v = np.gradient(q, step)
        load = (MODEL.link_inertia * np.gradient(v, step) + MODEL.gravity_stiffness * np.sin(q)
                + MODEL.link_coulomb_friction * np.tanh(v / 0.05))
        drive = q + load / stiffness
        drive_velocity = np.gradient(drive, step)
        torque = (MODEL.actuator_inertia * np.gradient(drive_velocity, step) + load
                  + drive_friction(drive_velocity, MODEL))
        energies.append(float(np.sum(np.abs(torque * drive_velocity)[inside])) * step)
    return energies[0] / energies[1]


def settle_time(t, value, target, band, after):
    """Time (s) from ``after`` until ``value`` stays within ``band`` of ``target``."""
    inside = np.abs(value / target - 1.0) <= band
    late = t >= after
    outside = np.nonzero(late & ~inside)[0]
    if outside.size == 0:
        return 0.0
    if outside[-1] == t.size - 1:
        return math.inf
    return float(t[outside[-1] + 1] - after)
