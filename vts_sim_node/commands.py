"""
Validation of actuator commands and the per-axis watchdog (no rclpy here).

A command is a ``sensor_msgs/JointState`` with exactly one joint name and one effort:
``drive`` with a torque at the gear output (N*m), or ``bearing`` with a bearing force (N).
Rules (README, "Bad input"): wrong joint name, wrong array length or a non-finite value
rejects the command (the last good one stays in force); a finite value beyond the drive's
limit is clamped to the limit. Both are counted and reported.
"""

import math
from typing import NamedTuple

from vts_control.core.errors import VtsError

#: s: the default age of an axis' last command beyond which its watchdog zeroes the current
WATCHDOG_TIMEOUT = 0.05


class CommandError(VtsError):
    """A command that cannot be applied; the message names the field and the value."""


class ParsedCommand(NamedTuple):
    """A valid command value and whether it had to be clamped."""

    value: float
    clamped: bool


def parse_command(names, positions, velocities, efforts, joint, limit, unit):
    """Check one command message's arrays; return the value to apply."""
    names = list(names)
    if names != [joint]:
        raise CommandError(f'name = {names!r}: expected [{joint!r}]')
    if len(efforts) != 1:
        raise CommandError(f'effort has {len(efforts)} values for 1 joint {joint!r}')
    for field, values in (('position', positions), ('velocity', velocities)):
        if len(values) not in (0, 1):
            raise CommandError(f'{field} has {len(values)} values for 1 joint {joint!r}')
    value = float(efforts[0])
    if not math.isfinite(value):
        raise CommandError(f'effort = {value!r} for {joint!r} is not finite')
    if abs(value) > limit:
        return ParsedCommand(math.copysign(limit, value), True)
    return ParsedCommand(value, False)


class Watchdog:
    """Trips when no valid command arrived for longer than ``timeout`` (sim time, s)."""

    def __init__(self, timeout):
        """Start tripped: nothing is commanded until a first command arrives."""
        self.timeout = timeout
        self.last = None
        self.trips = 0
        self._tripped = True

    def feed(self, now):
        """Record a valid command at time ``now``."""
        self.last = now

    def check(self, now):
        """Return True if commands are fresh at ``now``; count a new trip."""
        fresh = self.last is not None and now - self.last <= self.timeout + 1e-12
        if not fresh and not self._tripped:
            self.trips += 1
        self._tripped = not fresh
        return fresh

    @property
    def tripped(self):
        """Tell whether the axis is without fresh commands."""
        return self._tripped
