"""
Stiffness control: the dominant tone -> K_s,d (eq. (2)) -> q_s,d (eq. (11)) -> PID on the bearing.

``stiffness_target`` picks the stiffness for a tone: ``antiresonance`` uses eq. (2) (the paper);
``loss_aware`` minimises the all-losses energy per oscillation of the inverse-dynamics model
(friction + electrical, :mod:`vts_control.core.energy_map`) over the rod's range. Both
saturate at the rod's end stops and say so; below sqrt(m g l / I_l) no positive stiffness has
its antiresonance there (0.807 Hz with Table 1): the softest stiffness is used and reported.
"""

from dataclasses import dataclass
import math
from typing import NamedTuple

import numpy as np

from vts_control.core.energy_map import compute_energy_map
from vts_control.core.natural_dynamics import antiresonance_stiffness, min_antiresonance_omega
from vts_control.core.parameters import ParameterSpec, validate_fields
from vts_control.core.rod import stiffness_range

MODES = ('antiresonance', 'loss_aware')


class StiffnessTarget(NamedTuple):
    """Desired stiffness (N*m/rad), bearing position q_s (m), why it is limited, if it is."""

    stiffness: float
    bearing_position: float
    saturation: str        # '', 'below_antiresonance_band', 'soft_end', 'stiff_end'


def stiffness_target(tone, model, rod, mode='antiresonance', calibration=None):
    """Return the :class:`StiffnessTarget` for a tone (frequency Hz, amplitude rad)."""
    k_min, k_max = stiffness_range(rod)
    omega = 2.0 * math.pi * tone.frequency
    saturation = ''
    if mode == 'loss_aware':
        grid = np.linspace(k_min, k_max, 400)
        energy = compute_energy_map(model, grid, np.array([tone.frequency]),
                                    max(tone.amplitude, 1e-3), cases=('all',)).energy['all'][0]
        stiffness = float(grid[int(np.argmin(energy))])
    elif omega <= min_antiresonance_omega(model):
        stiffness, saturation = k_min, 'below_antiresonance_band'
    else:
        stiffness = float(antiresonance_stiffness(omega, model))        # eq. (2)
    if stiffness < k_min:
        stiffness, saturation = k_min, saturation or 'soft_end'
    elif stiffness > k_max:
        stiffness, saturation = k_max, 'stiff_end'
    length = (calibration.length_for(stiffness) if calibration is not None
              else rod.torsional_rigidity / stiffness)
    return StiffnessTarget(stiffness, length, saturation)


PID_SPEC = {
    'kp': ParameterSpec(20000.0, 'N/m', 0.0, 1e7, 'bearing PID proportional gain'),
    'ki': ParameterSpec(30000.0, 'N/(m*s)', 0.0, 1e8, 'bearing PID integral gain'),
    'kd': ParameterSpec(900.0, 'N*s/m', 0.0, 1e6, 'bearing PID derivative gain'),
    'output_limit': ParameterSpec(230.0, 'N', 0.0, 1e4, 'bearing force limit'),
    'rate_limit': ParameterSpec(0.4, 'm/s', 1e-6, 10.0, 'bearing setpoint rate limit'),
    'derivative_filter': ParameterSpec(50.0, 'Hz', 0.1, 1e4,
                                       'low-pass of the measured bearing velocity'),
    'acceleration_limit': ParameterSpec(
        0.0, 'm/s^2', 0.0, 1e3, 'setpoint acceleration limit: a time-optimal profile that '
        'stops at the target (0: a pure rate limit)'),
    'mass': ParameterSpec(0.0, 'kg', 0.0, 1e3, "feed-forward of the profile's acceleration"),
    'viscous': ParameterSpec(0.0, 'N*s/m', 0.0, 1e5, "feed-forward of the profile's velocity"),
    'coulomb': ParameterSpec(0.0, 'N', 0.0, 1e3, 'Coulomb friction feed-forward'),
    'push_feed_forward': ParameterSpec(
        0.0, '1', 0.0, 1.0, "share of the twisted rod's push on the bearing fed forward "
        '(-dE/dq_s of eq. (11), from the measured twist)'),
}


@dataclass(frozen=True)
class PidGains:
    """
    PID on the bearing position: gains (N/m, N/(m s), N s/m) and limits (:data:`PID_SPEC`).

    The last five shape the setpoint and feed it forward; their defaults keep the first
    release's PID (a pure rate limit, derivative on the measurement). With an
    ``acceleration_limit`` (m/s^2, 0: none) the setpoint follows a time-optimal profile
    that stops at the target; with ``velocity_feed_forward`` the derivative acts on the
    velocity error, and ``mass`` (kg), ``viscous`` (N s/m) and ``coulomb`` (N) feed the
    profile's force forward. Without them the bearing lags a 0.4 m/s ramp by about 20 mm and
    overshoots by 2-10 % of K_s at its end (measured). ``push_feed_forward`` (0-1) cancels
    that share of the rod's push (:func:`~vts_control.core.rod.rod_push`) given to
    :meth:`BearingPid.update`, beyond what the static friction holds (:func:`unheld_push`).
    """

    kp: float = PID_SPEC['kp'].default
    ki: float = PID_SPEC['ki'].default
    kd: float = PID_SPEC['kd'].default
    output_limit: float = PID_SPEC['output_limit'].default
    rate_limit: float = PID_SPEC['rate_limit'].default
    derivative_filter: float = PID_SPEC['derivative_filter'].default
    acceleration_limit: float = PID_SPEC['acceleration_limit'].default
    velocity_feed_forward: bool = False
    mass: float = PID_SPEC['mass'].default
    viscous: float = PID_SPEC['viscous'].default
    coulomb: float = PID_SPEC['coulomb'].default
    push_feed_forward: float = PID_SPEC['push_feed_forward'].default

    def __post_init__(self):
        """Validate against :data:`PID_SPEC`."""
        validate_fields(self, PID_SPEC, skip=('velocity_feed_forward',))


def unheld_push(push, friction):
    """
    Return the part of the rod's ``push`` (N) that a bearing at rest does not hold.

    Its static friction (``friction``, N, the Coulomb level fed forward) holds a push up to
    that level for free, as the drive's holds spring torque (issue 12): no current is spent
    on it, and at Figure 9 (a push of at most 3 N against 5 N) the bearing's force is the
    PID's alone.
    """
    return push - max(-friction, min(friction, push))


def profile_time(distance, rate, acceleration):
    """
    Return the time (s) the setpoint takes over ``distance`` (m): :meth:`BearingPid.advance`.

    At most ``rate`` (m/s); with an ``acceleration`` limit (m/s^2, 0: none) it speeds up and
    stops at that rate, v/a longer than a pure rate limit, or a triangle over a short move.
    """
    distance = abs(distance)
    if acceleration <= 0.0:
        return distance / rate
    if distance >= rate ** 2 / acceleration:
        return distance / rate + rate / acceleration
    return 2.0 * math.sqrt(distance / acceleration)


class BearingPid:
    """
    PID with derivative on measurement, clamping anti-windup and a setpoint rate limit.

    The time step comes from the caller (the stamps of the states): a late or missing state
    neither kicks the derivative (the velocity is the difference over the true step) nor
    winds the integral (a step longer than ``max_step`` counts as ``max_step`` there).
    """

    def __init__(self, gains, period=1e-3, max_step=0.01):
        """Start idle; :meth:`reset` sets the initial setpoint."""
        self.gains, self.period, self.max_step = gains, period, max_step
        self.setpoint = None
        self.integral = 0.0
        self.rate = 0.0
        self.last = None
        self.velocity = 0.0

    def reset(self, position):
        """Hold ``position`` from now on (bumpless: no integral, no derivative kick)."""
        self.setpoint, self.integral, self.rate, self.last = position, 0.0, 0.0, position
        self.velocity = 0.0

    def advance(self, target, dt):
        """Move the setpoint toward ``target``; return its (velocity, acceleration)."""
        g = self.gains
        remaining = target - self.setpoint
        if g.acceleration_limit <= 0.0:
            move = max(-g.rate_limit * dt, min(g.rate_limit * dt, remaining))
            self.setpoint += move
            return move / dt, 0.0
        limit = g.acceleration_limit
        wanted = math.copysign(min(g.rate_limit, math.sqrt(2.0 * limit * abs(remaining))),
                               remaining)
        velocity = self.velocity + max(-limit * dt, min(limit * dt, wanted - self.velocity))
        move = velocity * dt
        if abs(move) >= abs(remaining) and move * remaining >= 0.0:
            move, velocity = remaining, 0.0
        acceleration = (velocity - self.velocity) / dt
        self.setpoint += move
        self.velocity = velocity
        return velocity, acceleration

    def update(self, target, position, dt=None, push=0.0):
        """
        Return (force N, saturated) moving the rate-limited setpoint toward ``target``.

        ``dt``: the time (s) since the last update, from the stamps of the states (a lost
        state is a longer step); default the nominal period. ``push``: the rod's force on the
        bearing (N, +q_s); ``push_feed_forward`` of what the static friction does not hold
        (:func:`unheld_push`) is cancelled.
        """
        g = self.gains
        elapsed = self.period if dt is None or not dt > 0.0 else dt
        dt = min(elapsed, self.max_step)          # the setpoint and the integral
        if self.setpoint is None:
            self.reset(position)
        velocity, acceleration = self.advance(target, dt)
        alpha = 1.0 - math.exp(-2.0 * math.pi * g.derivative_filter * elapsed)
        self.rate += alpha * ((position - self.last) / elapsed - self.rate)
        self.last = position
        error = self.setpoint - position
        damping = g.kd * ((velocity if g.velocity_feed_forward else 0.0) - self.rate)
        feed_forward = g.mass * acceleration + g.viscous * velocity - g.push_feed_forward * (
            unheld_push(push, g.coulomb)) + (math.copysign(g.coulomb, velocity) if velocity
                                             else 0.0)
        unsaturated = g.kp * error + self.integral + damping + feed_forward
        saturated = abs(unsaturated) > g.output_limit
        # clamping anti-windup: integrate only while not pushing further into the limit
        if not saturated or unsaturated * error < 0.0:
            self.integral += g.ki * error * dt
        force = g.kp * error + self.integral + damping + feed_forward
        force = max(-g.output_limit, min(g.output_limit, force))
        return force, saturated
