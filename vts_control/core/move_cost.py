"""
Whether moving the counter bearing pays: its energy benefit against the cost of the move.

Benefit: the drive's energy per oscillation at the present stiffness minus that at the new
one, from the package's inverse-dynamics energy model (eqs. (5)-(7), with friction (3), (4),
:func:`vts_control.core.energy_map.compute_energy_map`), for the dominant tone's frequency
and amplitude, times the oscillations in the next ``horizon`` seconds. The loss case
follows the stiffness mode: ``friction`` (mechanical energy, whose minimum is the
antiresonance of eq. (2)) for ``antiresonance``, ``all`` (electrical, eqs. (8)-(10)) for
``loss_aware``, so that a move toward the mode's own optimum is always a benefit.

Cost: the electrical energy of the bearing move, from the bearing axis (a ball screw moving
the bearing against Coulomb and viscous friction; :class:`NominalBearingAxis`, the defaults are the
simulator's ``AXIS_SPEC``): over a distance d at speed v (the PID's setpoint rate limit,
or the loop's own speed ``d w_loop`` for a short move),
``E = (F_c + c v) d + R (F / k_F)^2 d / v + m v^2 / 2`` with ``F = F_c + c v`` (friction
work, copper loss while moving, the kinetic energy given to the equivalent mass and not
recovered), for a setpoint that jumps to its speed. A profile that speeds up and stops at
an acceleration a (a trapezoid, or a triangle of peak speed sqrt(a d)) gets the kinetic
energy back as it stops, less the copper loss of the force m a over the two ramps of v / a:
``E = F_c d + c (v d_c + 2 v^3 / (3 a)) + R / k_F^2 (2 (m a)^2 v / a + F^2 d_c / v)``, d_c
the distance at full speed (the electrical energy U I with its sign, as the simulator's
bearing ledger counts it). A change is made only if ``benefit > cost`` and the change is
larger than twice the stiffness uncertainty of the tone estimate (a change within the
estimate's noise is no benefit in expectation).
"""

from dataclasses import dataclass
import math
from typing import NamedTuple

import numpy as np

from vts_control.core.energy_map import compute_energy_map
from vts_control.core.parameters import ParameterSpec, validate_fields

BEARING_SPEC = {
    'coulomb_friction': ParameterSpec(5.0, 'N', 0.0, 1e4, 'bearing Coulomb friction'),
    'viscous_friction': ParameterSpec(50.0, 'N*s/m', 0.0, 1e6, 'bearing viscous friction'),
    'equivalent_mass': ParameterSpec(
        0.5 + 5e-6 * (2.0 * math.pi / 0.004) ** 2, 'kg', 1e-4, 1e4,
        'bearing mass plus the motor inertia reflected through the screw'),
    'force_constant': ParameterSpec(0.03 * 2.0 * math.pi / 0.004, 'N/A', 1e-6, 1e6,
                                    'bearing force per bearing motor current'),
    'resistance': ParameterSpec(1.0, 'ohm', 1e-6, 1e3, 'bearing motor terminal resistance'),
}

MOVE_SPEC = {
    'horizon': ParameterSpec(
        60.0, 's', 0.0, 3600.0, 'a move must pay within the next ... s of oscillation '
        '(0: always move)'),
    'significance': ParameterSpec(
        2.0, '1', 0.0, 100.0, 'a change must exceed this many standard deviations of K_s'),
}


@dataclass(frozen=True)
class NominalBearingAxis:
    """The counter-bearing axis for the move cost (see :data:`BEARING_SPEC`)."""

    coulomb_friction: float = BEARING_SPEC['coulomb_friction'].default
    viscous_friction: float = BEARING_SPEC['viscous_friction'].default
    equivalent_mass: float = BEARING_SPEC['equivalent_mass'].default
    force_constant: float = BEARING_SPEC['force_constant'].default
    resistance: float = BEARING_SPEC['resistance'].default

    def __post_init__(self):
        """Validate against :data:`BEARING_SPEC`."""
        validate_fields(self, BEARING_SPEC)


def move_energy(distance, axis, speed, loop_omega, acceleration=0.0):
    """
    Electrical energy (J) to move the bearing by ``distance`` (m); see the module docstring.

    ``acceleration`` (m/s^2): the setpoint profile's limit (0: the setpoint jumps to speed).
    """
    distance = abs(distance)
    if distance == 0.0:
        return 0.0
    v = min(speed, distance * loop_omega)
    if acceleration > 0.0:
        v = min(v, math.sqrt(acceleration * distance))
    force = axis.coulomb_friction + axis.viscous_friction * v
    if acceleration <= 0.0:
        copper = axis.resistance * (force / axis.force_constant) ** 2 * distance / v
        return force * distance + copper + 0.5 * axis.equivalent_mass * v ** 2
    ramp, cruise = v / acceleration, max(0.0, distance - v * v / acceleration)
    friction = axis.coulomb_friction * distance + axis.viscous_friction * (
        v * cruise + 2.0 * v ** 3 / (3.0 * acceleration))
    copper = axis.resistance / axis.force_constant ** 2 * (
        2.0 * (axis.equivalent_mass * acceleration) ** 2 * ramp + force ** 2 * cruise / v)
    return friction + copper


@dataclass(frozen=True)
class MoveSettings:
    """The move rule's settings (see :data:`MOVE_SPEC`)."""

    horizon: float = MOVE_SPEC['horizon'].default
    significance: float = MOVE_SPEC['significance'].default

    def __post_init__(self):
        """Validate against :data:`MOVE_SPEC`."""
        validate_fields(self, MOVE_SPEC)


class Decision(NamedTuple):
    """A proposed stiffness change: whether to make it, and the figures that decided."""

    move: bool
    benefit: float    # J over the horizon
    cost: float       # J
    reason: str


class MovePolicy:
    """The rule of the module docstring for one model, rod and axis."""

    def __init__(self, model, rod, axis=NominalBearingAxis(), settings=MoveSettings(),
                 mode='antiresonance', rate_limit=0.4, loop_omega=40.0,
                 acceleration_limit=0.0):
        """``rate_limit`` (m/s), ``loop_omega`` (rad/s), ``acceleration_limit`` (m/s^2): PID."""
        self.model, self.rod, self.axis = model, rod, axis
        # active length (m) of a stiffness: eq. (11); a scheduler with a calibration gives its map
        self.length_of = lambda stiffness: rod.torsional_rigidity / stiffness
        self.horizon, self.significance = settings.horizon, settings.significance
        self.case = 'all' if mode == 'loss_aware' else 'friction'
        self.rate_limit, self.loop_omega = rate_limit, loop_omega
        self.acceleration_limit = acceleration_limit

    def saving(self, frequency, amplitude, stiffness_from, stiffness_to):
        """
        Drive energy per oscillation (J) saved by going from one K_s to another.

        Evaluated at exactly the two stiffnesses (a grid would blunt the V-shaped minimum
        at the antiresonance and halve the saving of a small step).
        """
        pair = np.array(sorted((stiffness_from, stiffness_to)))
        energy = compute_energy_map(self.model, pair, np.array([frequency]),
                                    max(amplitude, 1e-4), cases=(self.case,),
                                    samples=64).energy[self.case][0]
        low_first = stiffness_from <= stiffness_to
        return float(energy[0] - energy[1]) if low_first else float(energy[1] - energy[0])

    def decide(self, tone, stiffness_from, stiffness_to, stiffness_sigma=0.0):
        """Return the :class:`Decision` for changing K_s,d (N*m/rad) for ``tone``."""
        cost = move_energy(self.length_of(stiffness_to) - self.length_of(stiffness_from),
                           self.axis, self.rate_limit, self.loop_omega, self.acceleration_limit)
        change = abs(stiffness_to - stiffness_from)
        if change == 0.0:
            return Decision(False, 0.0, 0.0, 'no change')
        if math.isfinite(stiffness_sigma) and change <= self.significance * stiffness_sigma:
            return Decision(False, 0.0, cost, f'change {change:.3g} N*m/rad within '
                            f'{self.significance:g} sigma = '
                            f'{self.significance * stiffness_sigma:.3g} N*m/rad')
        if self.horizon == 0.0:
            return Decision(True, math.inf, cost, 'always move (horizon 0)')
        per_oscillation = self.saving(tone.frequency, tone.amplitude, stiffness_from,
                                      stiffness_to)
        benefit = per_oscillation * tone.frequency * self.horizon
        if benefit > cost:
            return Decision(True, benefit, cost, f'pays: {benefit:.3g} J over '
                            f'{self.horizon:g} s > move {cost:.3g} J')
        return Decision(False, benefit, cost, f'does not pay: {benefit:.3g} J over '
                        f'{self.horizon:g} s <= move {cost:.3g} J')
