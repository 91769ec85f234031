"""
The states after a start, over which the start's velocity is fitted again (no rclpy).

A controller that starts (or restarts) mid-motion continues the link's oscillation as it
measures it in one state (:meth:`~vts_control.core.reference_generator.ReferenceGenerator.start`).
That state's link velocity is the driver's one-period difference of encoder counts: one
count per millisecond is 0.096 rad/s on the 2^16 link encoder, 6-11 % of a 5 deg motion at
1.6 Hz, and the fitted amplitude is off by as much (offline, a restart at a zero crossing
peaked at 1.32x the steady torque). So the states of the next :data:`ENTRY_TIME` are
gathered; the velocity at the last of them is the least-squares slope of the link
positions, with the curvature that eq. (1) gives there (within 0.3 % of the peak
velocity, 8 % from one state), and the reference starts again from that motion
(:meth:`~vts_control.core.reference_generator.ReferenceGenerator.restart`).
"""

from vts_control.core.motion_estimate import link_motion_estimate

#: s after a start over which its velocity is fitted (20 states at 1 kHz; by time, so a
#: slower driver's window spans no more of the motion: the curvature terms would not hold)
ENTRY_TIME = 0.019


def fitted_velocity(times, positions, acceleration, jerk, snap=0.0):
    """
    Return the velocity at ``times[-1]`` fitted to ``positions`` (rad) over ``times`` (s).

    The positions less the curvature known from the model (``acceleration``, ``jerk`` and
    ``snap`` at the last time, eq. (1)) are a straight line in time; its least-squares slope is the
    velocity, each encoder count's rounding averaged over the window.
    """
    last = times[-1]
    taus = [t - last for t in times]
    rests = [q - tau * tau * (acceleration / 2.0 + tau * (jerk / 6.0 + tau * snap / 24.0))
             for q, tau in zip(positions, taus)]
    mean_tau = sum(taus) / len(taus)
    mean_rest = sum(rests) / len(rests)
    spread = sum((tau - mean_tau) ** 2 for tau in taus)
    return sum((tau - mean_tau) * (rest - mean_rest)
               for tau, rest in zip(taus, rests)) / spread


class EntryWindow:
    """Collects the link positions after a start; then gives the start's motion anew."""

    def __init__(self, t, measured, span=ENTRY_TIME):
        """Begin at the start's state (time s, Measurement); gather ``span`` s of states."""
        self.span = float(span)
        self.times, self.positions, self.last = [], [], None
        self.add(t, measured)

    def add(self, t, measured):
        """Add one later state (a Measurement); tell whether the window is full."""
        self.times.append(float(t))
        self.positions.append(float(measured.link))
        self.last = measured
        return self.times[-1] - self.times[0] >= self.span - 1e-9

    def motion(self, model, rod):
        """
        Return (q, qdot, qdd, q3, q4) at the last state, as :func:`link_motion_estimate`.

        The jerk of eq. (1) depends on the velocity: two passes, the second from the fitted
        velocity (the first's error moves the jerk's correction by far below a count).
        """
        measured = self.last
        for _ in range(2):
            _, _, acceleration, jerk, snap = link_motion_estimate(measured, model, rod)
            velocity = fitted_velocity(self.times, self.positions, acceleration, jerk, snap)
            measured = measured._replace(link_velocity=velocity)
        return link_motion_estimate(measured, model, rod)
