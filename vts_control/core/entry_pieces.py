"""
The reference pieces a start enters by: out of the measured link motion (no rclpy).

A start (:class:`~vts_control.core.reference_generator.ReferenceGenerator`) continues the
motion it measures: as the harmonic motion that matches it (:class:`Oscillation`), or
brought to rest by a polynomial (:class:`Braking`). The first reference then equals the
measured motion (the polynomial up to the 4th derivative), so eq. (6) gives the torque the
drive is already applying. A link still on the trajectory it was given (a restart in
lock-step, a short stall) rejoins that trajectory instead (:func:`rejoin`).
"""

import math

import numpy as np

from vts_control.core.reference import Blend, derivative_coefficients, evaluate, falling, Hold
from vts_control.core.rod import stiffness_range
from vts_control.core.trajectory import MAX_DERIVATIVE, sine_derivatives


#: a stop out of a measured motion takes the longest time, or up to this many halvings of it
BRAKING_HALVINGS = 6
#: points over a stop at which its torque is judged
BRAKING_CHECKS = 41


def stop_weights(model, rod, stiffness=None):
    """
    Return the weights (s^2, s^-2) of q4 and q in a stop's torque over I_l + I_a.

    Eq. (6) linearised: tau = (I_l + I_a) qdd + I_l I_a / K_s q4 + m_l g l_l q (+ friction),
    K_s the given ``stiffness`` or else the middle (geometric) of the rod's range, eq. (11)
    between its end stops.
    """
    if stiffness is None:
        stiffness = math.sqrt(math.prod(stiffness_range(rod)))
    inertias = model.link_inertia + model.actuator_inertia
    return (model.link_inertia * model.actuator_inertia / (inertias * stiffness),
            model.gravity_stiffness / inertias)


def settling(start, span, orders):
    """
    Return the coefficients (ascending powers of tau) of a polynomial that settles.

    It starts with the derivatives ``start`` = (q, qdot, ...) at tau = 0, and its
    derivatives of the given ``orders`` are zero at tau = ``span`` (one more degree each).
    """
    given = [float(x) / math.factorial(i) for i, x in enumerate(start)]
    n = len(given)
    degrees = range(n, n + len(orders))
    matrix = np.array([[falling(i, k) * span ** (i - k) for i in degrees] for k in orders])
    rhs = -np.array([sum(falling(i, k) * given[i] * span ** (i - k) for i in range(k, n))
                     for k in orders])
    return np.concatenate([given, np.linalg.solve(matrix, rhs)])


class Braking:
    """
    Bring a moving link to rest with a polynomial over [t0, t0 + duration].

    It starts with the given derivatives (q, qdot, qdd, q3, q4: a polynomial of degree 8)
    and ends at rest (derivatives 1..4 zero), then holds.
    """

    def __init__(self, start, t0, duration):
        """``start`` = (q, qdot, ...) at ``t0``; at rest after ``duration`` s."""
        self.t0, self.duration = float(t0), float(duration)
        self.coefficients = settling(start, self.duration, range(1, MAX_DERIVATIVE + 1))
        self.stack = derivative_coefficients(self.coefficients)

    @classmethod
    def gentlest(cls, start, t0, longest, weights):
        """
        Return the Braking of ``start`` at ``t0`` with the least peak torque, in ``longest`` s.

        A polynomial that matches the measured jerk and snap and stops over T swings out
        as snap * T^4: over 4 s a snap of 1 rad/s^4 travels 13 deg, and a drive pushing
        7 N*m at a link still at rest (snap 167 rad/s^4) 1,600 deg (traced in a real-time
        run: a gap at the start of a blend, the link whirled to the 62 deg limit). So T is
        ``longest`` halved up to :data:`BRAKING_HALVINGS` times, the one with the least peak
        of |qdd| + w4 |q4| + wq |q - q(t0)| over the stop (``weights`` = (w4, wq),
        :func:`stop_weights`): a bound of the drive torque it asks for, over I_l + I_a.
        """
        w4, wq = weights
        best, best_cost = None, math.inf
        for halving in range(BRAKING_HALVINGS + 1):
            piece = cls(start, t0, longest / 2.0 ** halving)
            u = np.linspace(0.0, piece.duration, BRAKING_CHECKS)
            q, qdd, q4 = (np.polyval(piece.stack[k][::-1], u) for k in (0, 2, 4))
            cost = np.max(np.abs(qdd) + w4 * np.abs(q4) + wq * np.abs(q - q[0]))
            if cost < best_cost:
                best, best_cost = piece, cost
        return best

    def derivatives(self, t):
        """Return the polynomial's q..q^(4) at ``t`` (at rest after the end)."""
        if t - self.t0 > self.duration:
            return (evaluate(self.stack[:1], self.duration)[0], 0.0, 0.0, 0.0, 0.0)
        return tuple(evaluate(self.stack, max(t - self.t0, 0.0)))


class Oscillation:
    """A harmonic motion ``centre + a cos(w (t - t0)) + b sin(w (t - t0))`` (rad, rad/s)."""

    def __init__(self, centre, cosine, sine, omega, t0):
        """Oscillate about ``centre`` at ``omega`` rad/s from ``t0``."""
        self.centre, self.omega, self.t0 = float(centre), float(omega), float(t0)
        self.amplitude = math.hypot(cosine, sine)
        self.phase = math.atan2(cosine, sine)

    @classmethod
    def fit(cls, motion, t0):
        """
        Return the oscillation matching (q, qdot, qdd, q3, q4) at ``t0``, or None.

        Harmonic motion has q3 = -w^2 qdot and q4 = -w^2 qdd: w^2 is their least-squares
        fit, well conditioned at a turning point (qdot ~ 0, where q3 / qdot alone is noise:
        a restart there gave 3.5 Hz for a 1.6 Hz motion and 5x the torque) as at a zero
        crossing (qdd ~ 0); then qdd = -w^2 (q - centre).
        """
        q, v, a, j, s = (float(x) for x in motion[:5])
        weight = v * v + a * a
        if weight < 1e-6:
            return None
        square = -(j * v + s * a) / weight
        if not (2.0 * math.pi * 0.05) ** 2 <= square <= (2.0 * math.pi * 20.0) ** 2:
            return None
        omega = math.sqrt(square)
        centre = q + a / square
        return cls(centre, q - centre, v / omega, omega, t0)

    def derivatives(self, t):
        """Return q..q^(4) at ``t``."""
        out = sine_derivatives(self.amplitude, self.omega,
                               self.omega * (float(t) - self.t0) + self.phase)
        out[0] += self.centre
        return tuple(out)


class Offset:
    """A piece plus the straight line ``position + velocity (t - t0)`` (rad, rad/s)."""

    def __init__(self, piece, position, velocity, t0):
        """Add the line through (``t0``, ``position``) with slope ``velocity`` to ``piece``."""
        self.piece, self.t0 = piece, float(t0)
        self.position, self.velocity = float(position), float(velocity)

    def derivatives(self, t):
        """Return the piece's q..q^(4) at ``t``, q and qdot offset by the line."""
        q, v, a, j, s = self.piece.derivatives(t)
        return (q + self.position + self.velocity * (t - self.t0), v + self.velocity, a, j, s)


class Rejoined(Blend):
    """A :func:`rejoin`: ``target`` offset at ``t0`` by the line, the offset fading out."""

    def __init__(self, target, position, velocity, t0, duration):
        """Start ``position`` (rad), ``velocity`` (rad/s) off ``target``; the offset fades."""
        super().__init__(Offset(target, position, velocity, t0), target, t0, duration)
        self.target = target


#: the rejoin grid: points over its span at which the correction's acceleration is checked
REJOIN_CHECKS = 40


def rejoin(motion, target, t0, duration, limit, jerk_limit=math.inf):
    """
    Return the target corrected by the motion's offset from it at ``t0``, or None.

    The link is where ``motion`` = (q, qdot, qdd, ...) says, near the trajectory ``target``
    (a piece): the reference starts at the motion's q and qdot and the target's higher
    derivatives, and its offset in q and qdot fades out over ``duration`` with the smooth
    step. So the drive torque, which eq. (6) takes from the higher derivatives, is the one
    the trajectory asks for (one state's estimate of the jerk and snap of the link is off
    by up to the drive's friction: the 4th derivative of a restart in lock-step was 8 % off,
    and a fitted oscillation continuing it drifted 1.4 deg from the trajectory). Only if
    the motion's acceleration and the correction's differ from the target's by at most
    ``limit`` (rad/s^2), and its jerk by at most ``jerk_limit`` (rad/s^3): the jerk sets
    the drive's velocity (eq. (5): qdot_a = qdot_l + I_l q3 / K_s + ...), which its
    feedback holds stiffly (a step of 5.5 rad/s^3 out of a fading start cost a 23 N*m
    step); otherwise None, and the caller blends.
    """
    on = target.derivatives(t0)
    position, velocity = motion[0] - on[0], motion[1] - on[1]
    if not (abs(motion[2] - on[2]) <= limit and abs(motion[3] - on[3]) <= jerk_limit):
        return None
    # the correction alone: the blend is linear, so on a zero piece it is the offset that fades
    still = Hold(0.0)
    correction = Blend(Offset(still, position, velocity, t0), still, t0, duration)
    for t in np.linspace(t0, t0 + duration, REJOIN_CHECKS):
        if not abs(correction.derivatives(t)[2]) <= limit:
            return None
    return Rejoined(target, position, velocity, t0, duration)
