"""
The link controller's control law behind the interface the node uses (time-stamped calls).

``command(t, reference, measured)`` evaluates the reference where the command acts;
``hold(t, measured)`` is the fault hold: the drive holds its position and the link's swing is
damped through the spring (the drive's position reference moves against the link velocity,
``q_a,ref = q_hold - d qdot_l / K_s`` with ``d = 2 zeta I_l omega``, omega from eq. (2));
``reset()`` forgets the filter states after a gap.
"""

import math
from typing import NamedTuple

from vts_control.core.link_control import LinkControlGains, LinkController

HOLD_DAMPING = 0.5          # damping ratio the hold gives the link's swing
HOLD_BANDWIDTH = 5.0        # Hz, the drive's position loop in the hold
HOLD_TORQUE = 40.0          # N*m, torque limit of the hold


class Output(NamedTuple):
    """One step of the controller (N*m, rad, N*m/rad)."""

    torque: float
    feed_forward: float
    feedback: float
    saturated: bool
    tracking_error: float
    stiffness: float


class ControllerAdapter:
    """The control law of :mod:`vts_control.core.link_control` with stamps and a hold."""

    def __init__(self, model, rod, gains=LinkControlGains(), delay=1e-3):
        """Build the law for the nominal model and rod; ``delay`` is the command latency."""
        self.model, self.rod, self.delay = model, rod, delay
        self.law = LinkController(model, rod, gains)
        self.hold_position = None

    def check_gains(self, gains):
        """Refuse gains the law cannot use (the dataclass validated the ranges)."""
        LinkController(self.model, self.rod, gains)

    def set_gains(self, gains):
        """Use new gains from the next step on."""
        self.law = LinkController(self.model, self.rod, gains)

    def set_harmonics(self, components):
        """Take the tones of the current command (this law does not use them)."""

    def reset(self):
        """Forget the filter states (after a gap or a fault)."""
        self.law.velocities = None
        self.hold_position = None

    def command(self, t, reference, measured):
        """Return the drive torque for the state measured at ``t``."""
        self.hold_position = None
        out = self.law.command(reference(t), measured)
        return Output(*out)

    def hold(self, t, measured):
        """Return the damped-hold torque (the drive holds, the link's swing is damped)."""
        m = self.model
        stiffness = self.rod.torsional_rigidity / measured.bearing
        if self.hold_position is None:
            self.hold_position = measured.drive
        omega = math.sqrt((stiffness + m.gravity_stiffness) / m.link_inertia)
        damping = 2.0 * HOLD_DAMPING * m.link_inertia * omega
        target = self.hold_position - damping * measured.link_velocity / stiffness
        w = 2.0 * math.pi * HOLD_BANDWIDTH
        torque = (stiffness * (measured.drive - measured.link)
                  + m.actuator_inertia * w * w * (target - measured.drive)
                  - 2.0 * 0.9 * m.actuator_inertia * w * measured.drive_velocity)
        saturated = abs(torque) > HOLD_TORQUE
        torque = max(-HOLD_TORQUE, min(HOLD_TORQUE, torque))
        return Output(torque, 0.0, torque, saturated, 0.0, stiffness)
