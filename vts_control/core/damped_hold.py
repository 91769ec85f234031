"""
The safe damped hold for faults: the drive holds still, the link swing is damped by the spring.

With the drive held at q_a* the link is the single-mass oscillator of the antiresonance,
``I_l qdd_l = K_s (q_a - q_l) - m_l g l_l q_l`` (upper row of eq. (1)), natural frequency
w_a = sqrt((K_s + m_l g l_l) / I_l) (eq. (2)). Moving the hold point against the link
velocity, q_a* = q_a,0 - g qdot_l, puts a damping torque -K_s g qdot_l on the link:
damping ratio zeta = K_s g / (2 I_l w_a), so g = 2 zeta I_l w_a / K_s (scheduled with K_s).
The drive follows q_a* with a plain PD, ``tau = I_a w_h^2 (q_a* - q_a) - 2 zeta_h I_a w_h
qdot_a``, saturated; the spring is not cancelled.

A fault often comes with late commands, so the hold must stand them: with the spring torque
K_s (q_a - q_l) cancelled and w_h = 10 Hz (the design before 2026-12-22) the sampled loop
was unstable beyond 5-10 ms of command latency, and offline, from a 15 deg swing, the hold
whirled at its torque limit with 5 ms at 300 N*m/rad and 20 ms at 70.8 (seen in real time:
Figure 10 in processes beside a CPU hog, commands 4 ms late at the median, the link
swinging 23 deg and the drive 33 deg peak to peak at +-40 N*m for 8 s). The defaults here
(w_h 5 Hz, zeta_h 0.7, zeta 0.3) keep it stable up to 20 ms over the rod's whole range with
its slow poles damped at least 0.25 (an eigen-search over these gains and the share of the
spring cancelled). Only the measured positions and the driver's velocities are used (no
observer state: a fault may come from it); non-finite inputs give zero torque. Stability is
checked by eigen-analysis of the sampled, delayed loop
(:func:`vts_control.core.loop_analysis.hold_loop`).
"""

import math

#: damping ratio of the drive's position hold
HOLD_DRIVE_DAMPING = 0.7
#: the hold point moves at most this far from where the drive was when the hold began (rad)
HOLD_TRAVEL = 0.2
#: a hold that whirls has commands later than its design stands: saturated this share of its
#: states (a running mean over about :data:`WINDOW` states), or a link whose mean speed over
#: the last :data:`WINDOW` states is above :data:`CALM_SPEED` (rad/s) and not below
#: :data:`DECAY` x the window's before. It then softens once, to :data:`SOFTENED` x its drive
#: bandwidth (5 -> 2.5 Hz: the sampled loop stable up to about 35 ms of latency instead of
#: 20, its link swing damped more slowly)
SOFTEN_SHARE, WINDOW, CALM_SPEED, DECAY, SOFTENED = 0.4, 1000, 0.02, 0.9, 0.5


def hold_gains(model, stiffness, gains, softness=1.0):
    """Return (kp, kd, g) of the damped hold at stiffness K_s (``softness`` x the bandwidth)."""
    w_h = 2.0 * math.pi * gains.fault_drive_bandwidth * softness
    kp = model.actuator_inertia * w_h ** 2
    kd = 2.0 * HOLD_DRIVE_DAMPING * model.actuator_inertia * w_h
    w_a = math.sqrt((stiffness + model.gravity_stiffness) / model.link_inertia)
    return kp, kd, 2.0 * gains.fault_link_damping * model.link_inertia * w_a / stiffness


class DampedHold:
    """Hold the drive where it is and damp the link; :meth:`torque` once per state."""

    def __init__(self, model, rod, gains):
        """Nothing is held until the first :meth:`torque` (or after :meth:`release`)."""
        self.model, self.rod, self.gains = model, rod, gains
        self.release()

    def release(self):
        """Forget the hold point (and a softening): the next hold holds wherever the drive is."""
        self.position = None
        self.saturation, self.softness, self.news = 0.0, 1.0, ''
        self.speeds = (0.0, 0, None)        # (sum of |qdot_l|, states, last window's mean)

    def take_news(self):
        """Return, once, the line saying that the hold softened ('' if nothing new)."""
        news, self.news = self.news, ''
        return news

    def _judge(self, saturated, link_speed):
        """Soften once if the hold whirls (see :data:`SOFTEN_SHARE`)."""
        if self.softness != 1.0:
            return
        self.saturation += (float(saturated) - self.saturation) / WINDOW
        self.speeds = (self.speeds[0] + link_speed, self.speeds[1] + 1, self.speeds[2])
        why = ''
        if self.saturation > SOFTEN_SHARE:
            why = (f'saturated {100 * self.saturation:.0f} % of the time (limit '
                   f'{100 * SOFTEN_SHARE:.0f} %)')
        if self.speeds[1] == WINDOW:
            mean, before = self.speeds[0] / WINDOW, self.speeds[2]
            if mean > CALM_SPEED and before is not None and mean > DECAY * before:
                why = why or (f'the link swings on: mean speed {mean:.3f} rad/s over the last '
                              f'{WINDOW} states, {before:.3f} before (must fall below '
                              f'{DECAY:g}x)')
            self.speeds = (0.0, 0, mean)
        if why:
            self.softness = SOFTENED
            self.news = (f'damped hold {why}: commands later than it stands; softened to '
                         f'{SOFTENED * self.gains.fault_drive_bandwidth:g} Hz')

    def torque(self, measured):
        """Return (torque N*m, saturated) for one measurement; 0 N*m on non-finite input."""
        values = (measured.link, measured.link_velocity, measured.drive,
                  measured.drive_velocity, measured.bearing)
        if not all(math.isfinite(v) for v in values) or measured.bearing <= 0.0:
            return 0.0, False
        stiffness = self.rod.torsional_rigidity / measured.bearing
        if self.position is None:
            self.position = measured.drive
        kp, kd, g = hold_gains(self.model, stiffness, self.gains, self.softness)
        shift = max(-HOLD_TRAVEL, min(HOLD_TRAVEL, g * measured.link_velocity))
        torque = kp * (self.position - shift - measured.drive) - kd * measured.drive_velocity
        limit = self.gains.fault_torque_limit
        saturated = abs(torque) > limit
        self._judge(saturated, abs(measured.link_velocity))
        return (math.copysign(limit, torque), True) if saturated else (torque, False)
