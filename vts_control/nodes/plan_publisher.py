"""
The link controller's preview: what it is about to execute (issue 13, beyond the paper).

- ``link_plan/tones`` (sensor_msgs/JointState), with each accepted multisine: the command's
  exact tones, names ``tone_0`` ... with position = frequency [Hz], velocity = amplitude
  [rad], effort = phase [rad], and the pseudo-joints ``ramp`` and ``duration`` whose
  position is in s (duration inf: endless); header.stamp = when its blend begins;
- ``link_plan`` (trajectory_msgs/JointTrajectory, joint ``link``), with each accepted
  sampled trajectory or stop and every ``every`` s while a sampled trajectory runs: the
  planned q_l,d from 1 s back to ``horizon`` s ahead at 50 Hz; header.stamp = the time of
  its first point, ``time_from_start`` relative to it.

The stiffness controller schedules the counter bearing from them so that it arrives when the
new motion takes over. Points are evaluated on the reference's present piece (which a later
command does not change) on the intake's worker in real time, and published as bytes
(:mod:`.plan_cdr`), so the 1 kHz path never waits; on a composed real-time graph they leave
by the process's DDS outbox (:mod:`.dds_outbox`).
"""

import math

import numpy as np
from sensor_msgs.msg import JointState
from trajectory_msgs.msg import JointTrajectory
from vts_control.core.reference import positions
from vts_control.core.trajectory_commands import MultisineCommand, SplineCommand
from vts_control.nodes import topics
from vts_control.nodes.fast_path import FastPath
from vts_control.nodes.messages import NANOSECONDS, stamp_from_ns
from vts_control.nodes.plan_cdr import encode_plan

LOOKBACK, RATE = 1.0, 50.0      # s, Hz (the preview takes points up to 20 ms apart)


def plan_bytes(piece, now, horizon):
    """Return the serialized plan of ``piece``'s q_l,d from now - 1 s to now + horizon."""
    count = int(round((LOOKBACK + horizon) * RATE)) + 1
    start = now - LOOKBACK
    offsets = np.arange(count) / RATE
    return encode_plan(int(round(start * NANOSECONDS)), offsets,
                       positions(piece, start + offsets))


def tones_message(command, begin):
    """Return the JointState of a multisine command's tones, its blend beginning at ``begin``."""
    components = command.multisine.components
    msg = JointState(name=[f'tone_{i}' for i in range(len(components))] + ['ramp', 'duration'],
                     position=[c.frequency for c in components] + [
                         command.ramp, math.inf if command.duration is None
                         else command.duration],
                     velocity=[c.amplitude for c in components] + [0.0, 0.0],
                     effort=[c.phase for c in components] + [0.0, 0.0])
    msg.header.stamp = stamp_from_ns(int(round(begin * NANOSECONDS)))
    return msg


class PlanPublisher:
    """Publishes the preview of the module docstring."""

    def __init__(self, node, submit, horizon=3.0, every=0.5):
        """``submit(function)`` runs work off the 1 kHz path (or inline in lock-step)."""
        self.points_pub = node.create_publisher(JointTrajectory, topics.LINK_PLAN, 10)
        self.tones_pub = node.create_publisher(JointState, topics.LINK_PLAN_TONES, 10)
        self.node = node
        self.points_listeners = FastPath.watch(node, self.points_pub)
        self.tones_listeners = FastPath.watch(node, self.tones_pub)
        self.submit, self.horizon, self.every = submit, horizon, every
        self.refresh_at = math.inf           # next refresh of a running sampled trajectory

    def accepted(self, command, start, piece, now):
        """Announce a command accepted at ``now`` (its motion began at ``start``)."""
        if isinstance(command, MultisineCommand):
            self.refresh_at = math.inf
            if self.tones_listeners.count:
                FastPath.publish(self.node, self.tones_pub,
                                 tones_message(command, max(start, now)))
            return
        self.refresh_at = now + self.every if isinstance(command, SplineCommand) else math.inf
        self._points(piece, now)

    def tick(self, piece, now):
        """Refresh the points of a running sampled trajectory every ``every`` s."""
        if now >= self.refresh_at:
            self.refresh_at = now + self.every
            self._points(piece, now)

    def _points(self, piece, now):
        if self.points_listeners.count:
            node, publisher, horizon = self.node, self.points_pub, self.horizon
            self.submit(lambda: FastPath.publish(node, publisher,
                                                 plan_bytes(piece, now, horizon)))
