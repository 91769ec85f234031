"""
Link control: feedback linearization of the elastic joint with friction feed-forward.

The link angle is the flat output. From the reference q_l,d..q_l,d^(4):

- feed-forward actuator motion q_a,d, qdot_a,d, qdd_a,d from eq. (5) with the *current*
  stiffness K_s = G I_t / q_s (measured bearing position; its rate enters qdot_a,d);
- outer link loop: the spring torque the link needs for a_cmd = qdd_l,d + k_d e' + k_p e
  gives the actuator position reference q_a,ref = q_l + (I_l a_cmd + G_l(q_l) + tau_f,l)/K_s;
- inner drive loop with the spring torque cancelled (feedback linearization):
  tau = I_a qdd_a,d + K_s (q_a - q_l) + tau_f,a(qdot_a,d) + k_p,a (q_a,ref - q_a)
  + k_d,a (qdot_a,d - qdot_a), then saturated.

Near zero velocity: both friction signs are evaluated on *desired* velocities (smooth,
noise-free) with explicit smoothing widths, ``tanh(v / width)``. At antiresonance the drive
barely moves, so a ``sign()`` on the measured drive speed would chatter between +-tau_coul.
"""

from dataclasses import dataclass
import math
from typing import NamedTuple

from vts_control.core.friction import drive_friction, link_friction, smooth_sign, smooth_sign_rates
from vts_control.core.inverse_dynamics import link_load_torque
from vts_control.core.parameters import ParameterSpec, validate_fields

GAIN_SPEC = {
    'link_bandwidth': ParameterSpec(3.0, 'Hz', 0.01, 50.0, 'outer link loop bandwidth'),
    'link_damping': ParameterSpec(0.9, '1', 0.05, 5.0, 'outer link loop damping ratio'),
    'drive_bandwidth': ParameterSpec(10.0, 'Hz', 0.1, 200.0, 'inner drive loop bandwidth'),
    'drive_damping': ParameterSpec(0.9, '1', 0.05, 5.0, 'inner drive loop damping ratio'),
    'link_friction_smoothing': ParameterSpec(
        0.3, 'rad/s', 1e-4, 10.0, 'width of the link friction sign (3) in eq. (5)'),
    'drive_friction_smoothing': ParameterSpec(
        0.05, 'rad/s', 1e-4, 10.0, 'width of the drive friction sign (4) feed-forward'),
    'torque_limit': ParameterSpec(80.0, 'N*m', 0.1, 1e4, 'drive torque saturation'),
    'velocity_filter': ParameterSpec(
        15.0, 'Hz', 0.1, 1e4, 'low-pass on the velocity errors used by the feedback'),
    'control_period': ParameterSpec(1e-3, 's', 1e-5, 1.0, 'period of the control loop'),
}


@dataclass(frozen=True)
class LinkControlGains:
    """Gains and widths of the link controller (see :data:`GAIN_SPEC`)."""

    link_bandwidth: float = GAIN_SPEC['link_bandwidth'].default
    link_damping: float = GAIN_SPEC['link_damping'].default
    drive_bandwidth: float = GAIN_SPEC['drive_bandwidth'].default
    drive_damping: float = GAIN_SPEC['drive_damping'].default
    link_friction_smoothing: float = GAIN_SPEC['link_friction_smoothing'].default
    drive_friction_smoothing: float = GAIN_SPEC['drive_friction_smoothing'].default
    torque_limit: float = GAIN_SPEC['torque_limit'].default
    velocity_filter: float = GAIN_SPEC['velocity_filter'].default
    control_period: float = GAIN_SPEC['control_period'].default

    def __post_init__(self):
        """Validate against :data:`GAIN_SPEC`."""
        validate_fields(self, GAIN_SPEC)


class Measurement(NamedTuple):
    """Measured joint state (rad, rad/s; bearing in m, m/s)."""

    link: float
    link_velocity: float
    drive: float
    drive_velocity: float
    bearing: float
    bearing_velocity: float
    drive_torque: float = 0.0


class ControlOutput(NamedTuple):
    """One step of the controller: torque (N*m) and its parts, for ``~/state``."""

    torque: float
    feed_forward: float
    feedback: float
    saturated: bool
    tracking_error: float
    stiffness: float


def link_motion_estimate(measured, model, rod, smoothing=0.05):
    """
    Estimate the link's (q, qdot, qdd, q3, q4) from one measurement, via eq. (1).

    The upper row gives the link acceleration from the spring, ``qdd = (K_s (q_a - q_l) -
    m g l sin q_l - tau_f,l s(qdot_l)) / I_l``; the lower row with the measured drive torque
    (from the motor current) gives the drive acceleration, and differentiating the upper
    row (friction constant) gives jerk and snap. A bumpless start needs all of them: eq. (6)
    contains the 4th derivative of the reference.
    """
    stiffness = rod.torsional_rigidity / measured.bearing
    c = model.gravity_stiffness
    measured = Measurement(*(float(x) for x in measured))
    q, v = measured.link, measured.link_velocity
    spring = stiffness * (measured.drive - q)
    acceleration = (spring - c * math.sin(q)
                    - link_friction(v, model, smoothing)) / model.link_inertia
    drive_acceleration = (measured.drive_torque - spring - drive_friction(
        measured.drive_velocity, model, smoothing)) / model.actuator_inertia
    jerk = (stiffness * (measured.drive_velocity - v) - c * math.cos(q) * v) / model.link_inertia
    snap = (stiffness * (drive_acceleration - acceleration)
            - c * (math.cos(q) * acceleration - math.sin(q) * v ** 2)) / model.link_inertia
    return q, v, acceleration, jerk, snap


class LinkController:
    """The control law of the module docstring for one model, rod and gain set."""

    def __init__(self, model, rod, gains=LinkControlGains()):
        """Precompute the loop gains."""
        self.model, self.rod, self.gains = model, rod, gains
        w_l = 2.0 * math.pi * gains.link_bandwidth
        w_a = 2.0 * math.pi * gains.drive_bandwidth
        self.kp_link, self.kd_link = w_l ** 2, 2.0 * gains.link_damping * w_l
        self.kp_drive = model.actuator_inertia * w_a ** 2
        self.kd_drive = 2.0 * gains.drive_damping * model.actuator_inertia * w_a
        self.alpha = 1.0 - math.exp(-2.0 * math.pi * gains.velocity_filter
                                    * gains.control_period)
        self.velocities = None

    def filter_velocity_errors(self, link_error_rate, drive_error_rate):
        """
        Low-pass the velocity errors (first order, ``velocity_filter`` Hz).

        Velocity noise times the feedback gains is what costs energy in closed loop
        (DESIGN.md section 10). The *error* is filtered, not the measurement, so the
        tracked motion itself sees no filter lag; only the noise and the error are smoothed.
        """
        if self.velocities is None:
            self.velocities = [link_error_rate, drive_error_rate]
        else:
            self.velocities[0] += self.alpha * (link_error_rate - self.velocities[0])
            self.velocities[1] += self.alpha * (drive_error_rate - self.velocities[1])
        return self.velocities

    def command(self, reference, measured):
        """Return the drive torque for a reference stack (q..q^(4)) and a measurement."""
        m, g = self.model, self.gains
        stiffness = self.rod.torsional_rigidity / measured.bearing
        stiffness_rate = -stiffness * measured.bearing_velocity / measured.bearing
        link = [float(x) for x in reference]     # floats: the math path of the helpers
        sign = smooth_sign(link[1], g.link_friction_smoothing)
        rates = smooth_sign_rates(link[1], link[2], link[3], g.link_friction_smoothing)
        h, h_dot, h_ddot = link_load_torque(link, m, sign, rates)
        # eq. (5) with K_s(t): q_a,d = q_l,d + h / K_s
        q_a_d = link[0] + h / stiffness
        v_a_d = link[1] + h_dot / stiffness - h * stiffness_rate / stiffness ** 2
        a_a_d = link[2] + h_ddot / stiffness - 2.0 * h_dot * stiffness_rate / stiffness ** 2
        friction_ff = drive_friction(v_a_d, m, g.drive_friction_smoothing)
        feed_forward = m.actuator_inertia * a_a_d + stiffness * (q_a_d - link[0]) + friction_ff
        # outer link loop -> actuator position reference
        link_rate, drive_rate = self.filter_velocity_errors(
            link[1] - measured.link_velocity, v_a_d - measured.drive_velocity)
        error = link[0] - measured.link
        a_cmd = link[2] + self.kd_link * link_rate + self.kp_link * error
        h_ref = m.link_inertia * a_cmd + m.gravity_stiffness * math.sin(measured.link) + (
            m.link_coulomb_friction * sign)
        q_a_ref = measured.link + h_ref / stiffness
        torque = (m.actuator_inertia * a_a_d + stiffness * (measured.drive - measured.link)
                  + friction_ff + self.kp_drive * (q_a_ref - measured.drive)
                  + self.kd_drive * drive_rate)
        limit = g.torque_limit
        saturated = abs(torque) > limit
        if saturated:
            torque = math.copysign(limit, torque)
        return ControlOutput(torque, feed_forward, torque - feed_forward, saturated, error,
                             stiffness)
