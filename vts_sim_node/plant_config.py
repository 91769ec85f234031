"""
The configuration of the true plant: the bearing axis, the drives, Table 1 and the step.

Each group is a frozen dataclass validated against its spec (name, default, unit, range,
description), from which the simulator declares its ROS parameters
(:mod:`vts_sim_node.settings`).
"""

from dataclasses import dataclass
import math

from vts_control.core.errors import ParameterError
from vts_control.core.parameters import (
    ModelParameters, ParameterSpec, RodParameters, validate_fields)

AXIS_SPEC = {
    'bearing_mass': ParameterSpec(0.5, 'kg', 1e-4, 100.0, 'mass of the brass bearing + nut'),
    'screw_lead': ParameterSpec(0.004, 'm/rev', 1e-5, 1.0, 'ball-screw lead'),
    'motor_inertia': ParameterSpec(5e-6, 'kg*m^2', 0.0, 1.0, 'bearing motor rotor inertia'),
    'torque_constant': ParameterSpec(0.03, 'N*m/A', 1e-6, 10.0, 'bearing motor k_t'),
    'resistance': ParameterSpec(1.0, 'ohm', 1e-6, 1e3, 'bearing motor terminal resistance'),
    'inductance': ParameterSpec(5e-4, 'H', 1e-7, 10.0, 'bearing motor inductance'),
    'coulomb_friction': ParameterSpec(5.0, 'N', 0.0, 1e4, 'bearing Coulomb friction'),
    'viscous_friction': ParameterSpec(50.0, 'N*s/m', 0.0, 1e6, 'bearing viscous friction'),
}

DRIVE_SPEC = {
    'drive_current_limit': ParameterSpec(20.0, 'A', 0.0, 1e3, 'drive motor current limit'),
    'bearing_current_limit': ParameterSpec(5.0, 'A', 0.0, 1e3, 'bearing motor current limit'),
    'supply_voltage': ParameterSpec(48.0, 'V', 1.0, 1e3, 'voltage limit of both drives'),
    'current_loop_bandwidth': ParameterSpec(
        1000.0, 'Hz', 1.0, 1e5, 'closed-loop bandwidth of the current controllers'),
}


@dataclass(frozen=True)
class BearingAxis:
    """Counter-bearing axis: motor, ball screw and bearing (see :data:`AXIS_SPEC`)."""

    bearing_mass: float = AXIS_SPEC['bearing_mass'].default
    screw_lead: float = AXIS_SPEC['screw_lead'].default
    motor_inertia: float = AXIS_SPEC['motor_inertia'].default
    torque_constant: float = AXIS_SPEC['torque_constant'].default
    resistance: float = AXIS_SPEC['resistance'].default
    inductance: float = AXIS_SPEC['inductance'].default
    coulomb_friction: float = AXIS_SPEC['coulomb_friction'].default
    viscous_friction: float = AXIS_SPEC['viscous_friction'].default

    def __post_init__(self):
        """Validate against :data:`AXIS_SPEC`."""
        validate_fields(self, AXIS_SPEC)

    @property
    def transmission(self):
        """Motor angle per bearing travel, 2 pi / lead, in rad/m."""
        return 2.0 * math.pi / self.screw_lead

    @property
    def equivalent_mass(self):
        """Bearing mass plus the motor inertia reflected through the screw, in kg."""
        return self.bearing_mass + self.motor_inertia * self.transmission ** 2


@dataclass(frozen=True)
class DriveLimits:
    """Current-controlled drives: limits and current-loop bandwidth (:data:`DRIVE_SPEC`)."""

    drive_current_limit: float = DRIVE_SPEC['drive_current_limit'].default
    bearing_current_limit: float = DRIVE_SPEC['bearing_current_limit'].default
    supply_voltage: float = DRIVE_SPEC['supply_voltage'].default
    current_loop_bandwidth: float = DRIVE_SPEC['current_loop_bandwidth'].default

    def __post_init__(self):
        """Validate against :data:`DRIVE_SPEC`."""
        validate_fields(self, DRIVE_SPEC)


@dataclass(frozen=True)
class PlantConfig:
    """The true plant: mechanics (Table 1), rod, bearing axis, drives and the physics step."""

    model: ModelParameters = ModelParameters()
    rod: RodParameters = RodParameters()
    axis: BearingAxis = BearingAxis()
    limits: DriveLimits = DriveLimits()
    physics_step: float = 1e-4

    def __post_init__(self):
        """Refuse a physics step outside (0, 10 ms]."""
        if not (math.isfinite(self.physics_step) and 0.0 < self.physics_step <= 0.01):
            raise ParameterError('physics_step', self.physics_step,
                                 'allowed range is (0, 0.01] s')
