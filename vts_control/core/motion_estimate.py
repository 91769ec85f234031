"""
The link's motion from one measurement: q and its derivatives up to the 4th, via eq. (1).

A start or a re-entry of the reference needs all of them (eq. (6) contains the 4th
derivative of the reference); the link controller and its entry window take them from here.
"""

import math

from vts_control.core.friction import drive_friction, link_friction
from vts_control.core.measurement import Measurement


def link_motion_estimate(measured, model, rod, smoothing=0.05):
    """
    Estimate the link's (q, qdot, qdd, q3, q4) from one measurement, via eq. (1).

    The upper row gives the link acceleration from the spring, ``qdd = (K_s (q_a - q_l) -
    m g l sin q_l - tau_f,l s(qdot_l)) / I_l``; the lower row with the measured drive torque
    (from the motor current) gives the drive acceleration, and differentiating the upper
    row (friction constant) gives jerk and snap. A bumpless start needs all of them: eq. (6)
    contains the 4th derivative of the reference. A drive slower than ``smoothing`` (rad/s)
    is at rest, held by static friction up to the Coulomb level of eq. (4).
    """
    stiffness = rod.torsional_rigidity / measured.bearing
    c = model.gravity_stiffness
    measured = Measurement(*(float(x) for x in measured))
    q, v = measured.link, measured.link_velocity
    spring = stiffness * (measured.drive - q)
    acceleration = (spring - c * math.sin(q)
                    - link_friction(v, model, smoothing)) / model.link_inertia
    net = measured.drive_torque - spring
    if abs(measured.drive_velocity) <= smoothing:
        # a drive at rest stays there while its static friction holds the net torque (the
        # friction hold leans on it): only the excess beyond the Coulomb level accelerates
        net = math.copysign(max(0.0, abs(net) - model.drive_coulomb_friction), net)
    else:
        net -= drive_friction(measured.drive_velocity, model, smoothing)
    drive_acceleration = net / model.actuator_inertia
    jerk = (stiffness * (measured.drive_velocity - v) - c * math.cos(q) * v) / model.link_inertia
    snap = (stiffness * (drive_acceleration - acceleration)
            - c * (math.cos(q) * acceleration - math.sin(q) * v ** 2)) / model.link_inertia
    return q, v, acceleration, jerk, snap
