"""
The safe damped hold for faults: the drive holds still, the link swing is damped by the spring.

With the drive held at q_a* the link is the single-mass oscillator of the antiresonance,
``I_l qdd_l = K_s (q_a - q_l) - m_l g l_l q_l`` (upper row of eq. (1)), natural frequency
w_a = sqrt((K_s + m_l g l_l) / I_l) (eq. (2)). Moving the hold point against the link
velocity, q_a* = q_a,0 - g qdot_l, puts a damping torque -K_s g qdot_l on the link:
damping ratio zeta = K_s g / (2 I_l w_a), so g = 2 zeta I_l w_a / K_s (scheduled with K_s).
The drive follows q_a* with a PD whose spring torque is cancelled,
``tau = K_s (q_a - q_l) + I_a w_h^2 (q_a* - q_a) - 2 zeta_h I_a w_h qdot_a``, saturated.

Only the measured positions and the driver's velocities are used (no observer state: a
fault may come from it); non-finite inputs give zero torque. Stability over the rod's
whole range is checked by eigen-analysis of the sampled, delayed loop
(:func:`vts_control.core.loop_analysis.hold_loop`).
"""

import math

#: damping ratio of the drive's position hold
HOLD_DRIVE_DAMPING = 0.9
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
        torque = (stiffness * (measured.drive - measured.link)
                  + kp * (self.position - shift - measured.drive)
                  - kd * measured.drive_velocity)
        limit = self.gains.fault_torque_limit
        if abs(torque) > limit:
            return math.copysign(limit, torque), True
        return torque, False
