"""
``link_controller``: feedback linearization of the link with friction feed-forward.

Subscribes ``/vts/joint_states`` and the trajectory commands ``/vts/trajectory``
(trajectory_msgs/JointTrajectory, joint ``link``) and ``/vts/trajectory/multisine``
(std_msgs/String, YAML/JSON). Answers every state with ``/vts/drive/command`` stamped with
the state's time (lock-step keeps going), publishes ``/vts/link_reference`` and ``~/state``,
and answers each trajectory command on ``~/status`` (``accepted: ...``/``rejected: ...``).
The control law is :mod:`vts_control.core.link_control`.
"""

import time

from diagnostic_msgs.msg import DiagnosticArray
from rclpy.clock import Clock, ClockType
from rclpy.node import Node
from rclpy.qos import QoSProfile
from std_msgs.msg import Header, String
from trajectory_msgs.msg import JointTrajectory
from vts_control.core.link_control import (
    GAIN_SPEC, link_motion_estimate, LinkControlGains, LinkController, Measurement)
from vts_control.core.parameters import MODEL_SPEC, ModelParameters, ROD_SPEC, RodParameters
from vts_control.core.reference_generator import ReferenceGenerator
from vts_control.core.trajectory_commands import (
    CommandLimits, CommandRejected, parse_multisine, parse_sampled)
from vts_control.nodes import topics
from vts_control.nodes.guard import CallbackGuard
from vts_control.nodes.messages import (
    diagnostic_status, JointStatePublisher, NANOSECONDS, stamp_from_ns, subscribe_joint_states)
from vts_control.nodes.ros_params import build, declare
from vts_control.nodes.runner import run_node

QOS = QoSProfile(depth=10)
STATE_NAMES = ['tracking_error', 'torque', 'torque_feed_forward', 'torque_feedback',
               'saturated', 'stiffness', 'stale']


class LinkControllerNode(Node):
    """Thin wrapper: parameters and messages in, the core's control law, commands out."""

    def __init__(self, **kwargs):
        """Declare parameters (nominal model, rod, gains), wire the topics."""
        super().__init__('link_controller', **kwargs)
        model = build(ModelParameters, self, 'model', MODEL_SPEC)
        rod = build(RodParameters, self, 'rod', ROD_SPEC)
        gains = build(LinkControlGains, self, 'gains', GAIN_SPEC)
        self.controller = LinkController(model, rod, gains)
        self.reference = ReferenceGenerator(declare(self, 'ramp', 1.0,
                                                    'default blend-in time of commands [s]'))
        self.limits = CommandLimits(default_ramp=self.reference.default_ramp)
        self.state_timeout = declare(self, 'state_timeout', 0.1,
                                     'joint states older than this stop the torque [s, wall]')
        self.last_state_wall = None
        self.stale = False
        self.count = 0
        self.command_pub = JointStatePublisher(self, topics.DRIVE_COMMAND, ['drive'], QOS)
        self.reference_pub = JointStatePublisher(self, topics.LINK_REFERENCE, ['link'], QOS)
        self.state_pub = JointStatePublisher(self, '~/state', STATE_NAMES, QOS)
        self.guard = CallbackGuard(self)
        self.status_pub = self.guard.status_pub
        self.diag_pub = self.create_publisher(DiagnosticArray, topics.DIAGNOSTICS, 10)
        self.last_stamp = 0
        subscribe_joint_states(self, topics.JOINT_STATES, self.on_state, QOS)
        self.guard.subscribe_message(String, topics.MULTISINE, self.on_multisine, 10)
        self.guard.subscribe_message(JointTrajectory, topics.TRAJECTORY, self.on_trajectory, 10)
        self.create_timer(0.05, self.guard.wrap(self.check_stale, 'stale check'),
                          clock=Clock(clock_type=ClockType.STEADY_TIME))
        self.now = None
        self.pending = None

    def on_state(self, msg):
        """Compute and publish the drive command for one joint state."""
        self.last_state_wall = time.monotonic()
        if self.stale:
            self.stale = False
            self.report_diagnostics('OK', 'joint states are fresh again')
        index = {name: i for i, name in enumerate(msg.name)}
        try:
            p, v = msg.position, msg.velocity
            i, j, k = index['link'], index['drive'], index['bearing']
            measured = Measurement(p[i], v[i], p[j], v[j], p[k], v[k], msg.effort[j])
        except (KeyError, IndexError):
            return
        now = msg.stamp_ns / NANOSECONDS
        self.now, self.last_stamp = now, msg.stamp_ns
        if not self.reference.started:
            self.reference.start(link_motion_estimate(measured, self.controller.model,
                                                      self.controller.rod), now)
            if self.pending is not None:
                self.reference.apply(self.pending[0], now)
                self.pending = None
        reference = self.reference.derivatives(now)
        out = self.controller.command(reference, measured)
        self.command_pub.publish(msg.stamp_ns, effort=(out.torque,))
        if self.reference_pub.listened():     # the optional topics go only to listeners
            self.reference_pub.publish(msg.stamp_ns, (reference[0],), (reference[1],),
                                       (reference[2],))
        if self.state_pub.listened():
            self.state_pub.publish(msg.stamp_ns, (
                out.tracking_error, out.torque, out.feed_forward, out.feedback,
                float(out.saturated), out.stiffness, 0.0))
        self.count += 1
        if self.count % 1000 == 0:
            self.report_diagnostics('WARN' if out.saturated else 'OK',
                                    f'tracking {self.reference.description}')

    def respond(self, accepted, text):
        """Answer a trajectory command on ``~/status`` and in the log."""
        line = f'{"accepted" if accepted else "rejected"}: {text}'
        # (one severity per call site: rclpy refuses to change it between calls)
        if accepted:
            self.get_logger().info(line)
        else:
            self.get_logger().warn(line)
        self.status_pub.publish(String(data=line))

    def _apply(self, command, what):
        if self.now is None:      # before the first state: applied when it arrives
            self.pending = (command, what)
            self.respond(True, f'{what} (queued until the first joint state)')
            return
        self.reference.apply(command, self.now)
        self.respond(True, what)

    def on_multisine(self, msg):
        """Validate a multisine/stop document; on success blend into it."""
        try:
            command = parse_multisine(msg.data, self.limits)
        except CommandRejected as error:
            self.respond(False, str(error))
            return
        self._apply(command, type(command).__name__.replace('Command', '').lower())

    def on_trajectory(self, msg):
        """Validate a sampled link trajectory; on success blend into its spline."""
        try:
            for i, point in enumerate(msg.points):
                if len(point.positions) != 1:
                    raise CommandRejected(f'points[{i}].positions has {len(point.positions)} '
                                          f'values for 1 joint')
            command = parse_sampled(
                msg.joint_names,
                [p.time_from_start.sec + p.time_from_start.nanosec * 1e-9 for p in msg.points],
                [p.positions[0] for p in msg.points],
                [p.velocities[0] for p in msg.points if len(p.velocities)],
                [p.accelerations[0] for p in msg.points if len(p.accelerations)],
                self.limits)
        except CommandRejected as error:
            self.respond(False, str(error))
            return
        self._apply(command, f'trajectory of {len(command.times)} points')

    def check_stale(self):
        """
        Real time: joint states older than ``state_timeout`` (wall) stop the torque.

        Off while a ``/clock`` publisher exists: simulated time may pause (lock-step waits
        for the slowest node) and a zero torque sent then would overwrite this step's answer.
        """
        if self.last_state_wall is None or self.stale or self.count_publishers('/clock'):
            return
        if time.monotonic() - self.last_state_wall > self.state_timeout:
            self.stale = True
            now = self.get_clock().now().nanoseconds
            self.command_pub.publish(now, effort=(0.0,))
            self.state_pub.publish(now, (0.0,) * (len(STATE_NAMES) - 1) + (1.0,))
            self.report_diagnostics('ERROR', f'joint states older than {self.state_timeout:g} '
                                    f's: torque command set to zero')

    def report_diagnostics(self, level, message):
        """Publish one status on /diagnostics."""
        self.diag_pub.publish(DiagnosticArray(
            header=Header(stamp=stamp_from_ns(self.last_stamp)), status=[diagnostic_status(
                self, level, message,
                {'states': self.count, 'reference': self.reference.description})]))


def main(args=None):
    """Run the link controller (``ros2 run vts_control link_controller``)."""
    run_node(LinkControllerNode, args)


if __name__ == '__main__':
    main()
