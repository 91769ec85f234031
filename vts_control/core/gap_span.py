"""
The velocities after a gap in the states, from the motion before it and the positions after.

After a gap longer than the observer bridges (``gains.bridge_limit``) a re-entry took the
link's motion from one state: its velocities are the encoders' one-period differences, off by
up to a count per period (0.096 rad/s on the 2^16 link encoder), and eq. (1)'s jerk,
``(K_s (qdot_a - qdot_l) - ...) / I_l``, by up to 10 rad/s^3 from them. Such a jerk failed
the rejoin check (2.5 rad/s^3) for a link still on its trajectory, and the reference blended
out of a tone fitted to that noise: offline, 5 deg at 1.6 Hz, 12 phases, up to 1.27x the
steady torque peak after 50 ms without states, 1.44x after 60 ms, 2.27x after 100 ms.

Across the gap the link is a pendulum on a spring whose ends are measured at both sides: its
position q(tau) is a quartic with the position, velocity and acceleration of the observer's
last state at tau = 0, and the measured position and the acceleration of eq. (1) at the
state after the gap (tau = h); its slope there is the link velocity. The drive, pushed by a
held command and its friction, is taken at a constant acceleration between the two
positions. With them the same gaps peak at 1.14x, 1.08x and 1.08x (``python
bench/bench_restarts.py --events gap``). Beyond :data:`SPAN_LIMIT` neither form holds; the
measurement's velocities are used, as before.
"""

import math
from typing import NamedTuple

#: s: the longest gap spanned (one tone after 149 ms: 1.22x against 2.87x with the
#: measured velocities; the motions of several tones gained nothing beyond 60 ms, and lost
#: nothing up to 150 ms)
SPAN_LIMIT = 0.15


class Velocities(NamedTuple):
    """Link and drive velocities (rad/s) at the state after a gap."""

    link: float
    drive: float


def link_acceleration(link, drive, stiffness, disturbance, model):
    """Return the link's acceleration (rad/s^2) of eq. (1) with the observer's disturbance."""
    return (stiffness * (drive - link) - model.gravity_stiffness * math.sin(link)
            + disturbance) / model.link_inertia


def spanned_velocities(before, span, measured, stiffness, model):
    """
    Return the :class:`Velocities` at ``measured``, ``span`` s after the state ``before``.

    ``before``: the observer's (q_l, qdot_l, q_a, qdot_a, d_l, d_a) at its last state;
    ``measured``: the state after the gap (a Measurement; its positions are used).
    """
    q0, v0, drive0, drive_velocity0, disturbance = before[:5]
    h = float(span)
    a0 = link_acceleration(q0, drive0, stiffness, disturbance, model)
    a1 = link_acceleration(measured.link, measured.drive, stiffness, disturbance, model)
    # q(tau) = q0 + v0 tau + a0 tau^2 / 2 + c3 tau^3 + c4 tau^4 with q(h) = q1, q''(h) = a1
    rest = measured.link - q0 - v0 * h - 0.5 * a0 * h * h
    c4 = ((a1 - a0) - 6.0 * rest / (h * h)) / (6.0 * h * h)
    link = v0 + a0 * h + 3.0 * rest / h + c4 * h ** 3
    drive = 2.0 * (measured.drive - drive0) / h - drive_velocity0
    return Velocities(link, drive)
