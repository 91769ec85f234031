"""
The first link controller (``mode: classic``): a cascade on the flatness feed-forward.

- outer link loop: the spring torque the link needs for a_cmd = qdd_l,d + k_d e' + k_p e
  gives the actuator position reference q_a,ref = q_l + (I_l a_cmd + G_l(q_l) + tau_f,l)/K_s
  (the upper row of eq. (1) solved for q_a, as eq. (5) does for the reference);
- inner drive loop with the spring torque cancelled (feedback linearization):
  tau = I_a qdd_a,d + K_s (q_a - q_l) + tau_f,a(qdot_a,d) + k_p,a (q_a,ref - q_a)
  + k_d,a (qdot_a,d - qdot_a).

The velocity *errors* are low-passed (``velocity_filter``) with the time step taken from
the stamps. Kept selectable beside the observer-based law so that one benchmark run shows
both; its gains were 3 Hz / 10 Hz (:data:`vts_control.core.gains.CLASSIC_GAINS`).
"""

import math


class ClassicLaw:
    """Cascade link/drive PD on measured positions and filtered velocity errors."""

    def __init__(self, model, gains):
        """Precompute the loop gains of ``gains`` (bandwidths in Hz)."""
        self.model, self.gains = model, gains
        w_l = 2.0 * math.pi * gains.link_bandwidth
        w_a = 2.0 * math.pi * gains.drive_bandwidth
        self.kp_link, self.kd_link = w_l ** 2, 2.0 * gains.link_damping * w_l
        self.kp_drive = model.actuator_inertia * w_a ** 2
        self.kd_drive = 2.0 * gains.drive_damping * model.actuator_inertia * w_a
        self.rate = 2.0 * math.pi * gains.velocity_filter
        self.reset()

    def reset(self):
        """Forget the filtered velocity errors."""
        self.velocities = None

    def filter_velocity_errors(self, dt, link_error_rate, drive_error_rate):
        """
        Low-pass the velocity errors over ``dt`` s (first order, ``velocity_filter`` Hz).

        The *error* is filtered, not the measurement, so the tracked motion sees no filter
        lag; only the noise and the error are smoothed. A long ``dt`` (missed states) just
        moves the filter further toward the new value: no spike.
        """
        v = self.velocities
        if v is None:
            self.velocities = v = [link_error_rate, drive_error_rate]
        else:
            alpha = 1.0 - math.exp(-self.rate * dt)
            v[0] += alpha * (link_error_rate - v[0])
            v[1] += alpha * (drive_error_rate - v[1])
        return v

    def torque(self, dt, ff, measured, stiffness):
        """Return the unsaturated torque for the feed-forward ``ff`` and a measurement."""
        m = self.model
        link_rate, drive_rate = self.filter_velocity_errors(
            dt, ff.link[1] - measured.link_velocity, ff.drive_velocity - measured.drive_velocity)
        error = ff.link[0] - measured.link
        a_cmd = ff.link[2] + self.kd_link * link_rate + self.kp_link * error
        h_ref = m.link_inertia * a_cmd + m.gravity_stiffness * math.sin(measured.link) + (
            m.link_coulomb_friction * ff.link_friction_sign)
        q_a_ref = measured.link + h_ref / stiffness
        return (m.actuator_inertia * ff.drive_acceleration
                + stiffness * (measured.drive - measured.link) + ff.friction
                + self.kp_drive * (q_a_ref - measured.drive) + self.kd_drive * drive_rate)
