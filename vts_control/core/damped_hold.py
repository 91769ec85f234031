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


def hold_gains(model, stiffness, gains):
    """Return (kp, kd, g) of the damped hold at stiffness K_s (plain floats)."""
    w_h = 2.0 * math.pi * gains.fault_drive_bandwidth
    kp = model.actuator_inertia * w_h ** 2
    kd = 2.0 * HOLD_DRIVE_DAMPING * model.actuator_inertia * w_h
    w_a = math.sqrt((stiffness + model.gravity_stiffness) / model.link_inertia)
    return kp, kd, 2.0 * gains.fault_link_damping * model.link_inertia * w_a / stiffness


class DampedHold:
    """Hold the drive where it is and damp the link; :meth:`torque` once per state."""

    def __init__(self, model, rod, gains):
        """Nothing is held until the first :meth:`torque` (or after :meth:`release`)."""
        self.model, self.rod, self.gains = model, rod, gains
        self.position = None

    def release(self):
        """Forget the hold point: the next hold holds wherever the drive is then."""
        self.position = None

    def torque(self, measured):
        """Return (torque N*m, saturated) for one measurement; 0 N*m on non-finite input."""
        values = (measured.link, measured.link_velocity, measured.drive,
                  measured.drive_velocity, measured.bearing)
        if not all(math.isfinite(v) for v in values) or measured.bearing <= 0.0:
            return 0.0, False
        stiffness = self.rod.torsional_rigidity / measured.bearing
        if self.position is None:
            self.position = measured.drive
        kp, kd, g = hold_gains(self.model, stiffness, self.gains)
        shift = max(-HOLD_TRAVEL, min(HOLD_TRAVEL, g * measured.link_velocity))
        torque = kp * (self.position - shift - measured.drive) - kd * measured.drive_velocity
        limit = self.gains.fault_torque_limit
        if abs(torque) > limit:
            return math.copysign(limit, torque), True
        return torque, False
