"""
Back onto a trajectory after a gap: the measured motion's offset from it, settled (no rclpy).

After a gap in the states the link is near the trajectory it was on, but not on it: the
drive ran on the held command, so its velocity and its torque no longer match what the
trajectory asks (eqs. (5), (6): the link's jerk sets the drive's velocity, its 4th derivative
the drive's torque). A re-entry that takes the trajectory's higher derivatives at once (a
:func:`~vts_control.core.entry_pieces.rejoin`) or a tone fitted to the state (which matches
q, qdot and qdd, not the jerk) steps the drive's reference: offline, the dual sine 1.6 +
2.4 Hz after 100 ms without states asked for a drive velocity 128 deg/s off the measured
one, and the drive saturated at 80 N*m (2.20x the steady peak).

:class:`Corrected` is the trajectory plus a polynomial that starts at the measured motion's
offset from it in q..q^(3) and settles to zero with every derivative up to the 4th. Those
four are the plant's state (eq. (1): the link's acceleration is the spring's twist, its jerk
the twist's rate, so the drive's position and velocity), which a command cannot step; the
4th derivative is the drive's torque, which it can, so that one starts where the settling
puts it. :func:`corrected` picks the duration by the least peak of the torque eq. (6) asks
for over it (:func:`~vts_control.core.entry_pieces.stop_weights`) with the correction's
largest excursion weighed beside it (:data:`SWING_COST`).
"""

import math

import numpy as np

from vts_control.core.entry_pieces import Rejoined, settling
from vts_control.core.reference import (
    Blend, derivative_coefficients, evaluate, falling, ORDERS, positions)
from vts_control.core.trajectory_commands import CommandLimits

#: durations tried, as fractions of the longest: steps of 1/sqrt(2), down to 1/45
SETTLING_FRACTIONS = tuple(2.0 ** (-k / 2.0) for k in range(12))
#: s^-2: what the correction's largest excursion from the target weighs, per rad, beside
#: the peak torque over I_l + I_a (1 deg as 3.6 N*m at Table 1). Eq. (6) asks almost no
#: torque of a slow swing of the stiff link and drive together against gravity: without the
#: weight the dual sine 1.6 + 2.4 Hz after 100 ms without states left its trajectory by 26
#: deg; with it by 11 deg at 1.31x the steady torque (the re-entry before: 27 deg, 2.20x).
#: A weight of 200-400 kept it within 4.7 deg at 2.04x
SWING_COST = 100.0
#: points of the longest duration at which the torque is judged, denser near the start
TORQUE_CHECKS = 41


def _unit_settling():
    """Return K (5 x 4): the coefficients of u^4..u^8 settling u^0..u^3's at u = 1."""
    return np.column_stack([settling(np.eye(4)[k] * math.factorial(k), 1.0, ORDERS)[4:]
                            for k in range(4)])


UNIT_SETTLING = _unit_settling()
#: d^2/du^2 and d^4/du^4 of ascending coefficients of degree 8, as matrices
SECOND, FOURTH = (np.array([[falling(i, k) if i == j + k else 0.0 for i in range(9)]
                            for j in range(9 - k)]) for k in (2, 4))


def settled(offsets, duration):
    """
    Return the ascending coefficients in u = tau / ``duration`` of the settling correction.

    It starts with ``offsets`` = (q, qdot, qdd, q3) at u = 0 and its derivatives 0..4 are
    zero at u = 1 (:func:`~vts_control.core.entry_pieces.settling`, solved once for span 1).
    """
    given = np.array([x * duration ** k / math.factorial(k) for k, x in enumerate(offsets)])
    return np.concatenate([given, UNIT_SETTLING @ given])


class Corrected(Blend):
    """``target`` plus ``offsets`` (q, qdot, qdd, q3) at ``t0``, settled in ``duration`` s."""

    def __init__(self, target, offsets, t0, duration):
        """Start ``offsets`` off ``target`` at ``t0``; ``target`` alone after ``duration``."""
        super().__init__(target, target, t0, duration)
        self.target = target
        unit = settled(offsets, self.duration)
        self.stack = derivative_coefficients(unit / self.duration ** np.arange(unit.size))

    def offset(self, tau):
        """Return the correction's q..q^(4) at ``tau`` s after ``t0`` (array or float)."""
        tau = np.clip(tau, 0.0, self.duration)
        return [np.polyval(c[::-1], tau) for c in self.stack]

    def positions(self, times):
        """Return q at each of ``times`` (see :func:`~vts_control.core.reference.positions`)."""
        times = np.asarray(times, dtype=float)
        return positions(self.target, times) + self.offset(times - self.t0)[0]

    def derivatives(self, t):
        """Return the target's q..q^(4) at ``t`` plus the correction's."""
        on = self.target.derivatives(t)
        if t >= self.t0 + self.duration:
            return on
        return tuple(a + b for a, b in zip(on, evaluate(self.stack, max(t - self.t0, 0.0))))


def uncorrected(piece):
    """Return the piece a correction or a rejoin corrects (``piece`` itself if none)."""
    while isinstance(piece, (Rejoined, Corrected)):
        piece = piece.target
    return piece


def corrected(motion, target, t0, longest, weights):
    """
    Return the :class:`Corrected` ``target`` from ``motion`` at ``t0`` gentlest in torque.

    ``motion`` = (q, qdot, qdd, q3, ...) measured; its offset from the target in q..q3 is
    settled. The duration is ``longest`` times one of :data:`SETTLING_FRACTIONS`, the one
    whose reference asks the least peak of |qdd + w4 q4 + wq q| (``weights`` = (w4, wq) at
    the present stiffness: eq. (6) over I_l + I_a, friction aside) plus :data:`SWING_COST`
    times the correction's largest |q|. None if every one leaves the positions a command
    may ask.
    """
    w4, wq = weights
    on = target.derivatives(t0)
    offsets = [float(m) - o for m, o in zip(motion[:4], on)]
    tau = longest * np.linspace(0.0, 1.0, TORQUE_CHECKS) ** 2
    q_on, _, qdd_on, _, q4_on = np.array([target.derivatives(t0 + float(u)) for u in tau]).T
    best, least = None, math.inf
    for fraction in SETTLING_FRACTIONS:
        duration = longest * fraction
        inside = tau <= duration
        powers = np.vander(tau[inside] / duration, 9, increasing=True)
        unit = settled(offsets, duration)
        swing = powers @ unit
        q = q_on[inside] + swing
        qdd = qdd_on[inside] + powers[:, :7] @ (SECOND @ unit) / duration ** 2
        q4 = q4_on[inside] + powers[:, :5] @ (FOURTH @ unit) / duration ** 4
        cost = (float(np.max(np.abs(qdd + w4 * q4 + wq * q)))
                + SWING_COST * float(np.max(np.abs(swing))))
        if cost < least and float(np.max(np.abs(q))) <= CommandLimits.position:
            best, least = duration, cost
    return None if best is None else Corrected(target, offsets, t0, best)
