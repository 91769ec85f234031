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
from rclpy.node import Node
from rclpy.qos import QoSProfile
from sensor_msgs.msg import JointState
from std_msgs.msg import String
from trajectory_msgs.msg import JointTrajectory
from vts_control.core.link_control import (
    GAIN_SPEC, link_motion_estimate, LinkControlGains, LinkController, Measurement)
from vts_control.core.parameters import MODEL_SPEC, ModelParameters, ROD_SPEC, RodParameters
from vts_control.core.reference_generator import ReferenceGenerator
from vts_control.core.trajectory_commands import (
    CommandLimits, CommandRejected, parse_multisine, parse_sampled)
from vts_control.nodes.messages import diagnostic_status, NANOSECONDS, stamp_to_ns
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
        self.command_pub = self.create_publisher(JointState, '/vts/drive/command', QOS)
        self.reference_pub = self.create_publisher(JointState, '/vts/link_reference', QOS)
        self.state_pub = self.create_publisher(JointState, '~/state', QOS)
        self.status_pub = self.create_publisher(String, '~/status', 10)
        self.diag_pub = self.create_publisher(DiagnosticArray, '/diagnostics', 10)
        self.command_msg = JointState(name=['drive'], effort=[0.0])
        self.reference_msg = JointState(name=['link'])
        self.state_msg = JointState(name=STATE_NAMES)
        self.create_subscription(JointState, '/vts/joint_states', self.on_state, QOS)
        self.create_subscription(String, '/vts/trajectory/multisine', self.on_multisine, 10)
        self.create_subscription(JointTrajectory, '/vts/trajectory', self.on_trajectory, 10)
        self.create_timer(0.05, self.check_stale)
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
        now = stamp_to_ns(msg.header.stamp) / NANOSECONDS
        self.now = now
        if not self.reference.started:
            self.reference.start(link_motion_estimate(measured, self.controller.model,
                                                      self.controller.rod), now)
            if self.pending is not None:
                self.reference.apply(self.pending[0], now)
                self.pending = None
        reference = self.reference.derivatives(now)
        out = self.controller.command(reference, measured)
        self.command_msg.header.stamp = msg.header.stamp
        self.command_msg.effort = [out.torque]
        self.command_pub.publish(self.command_msg)
        self.reference_msg.header.stamp = msg.header.stamp
        self.reference_msg.position = [float(reference[0])]
        self.reference_msg.velocity = [float(reference[1])]
        self.reference_msg.effort = [float(reference[2])]
        self.reference_pub.publish(self.reference_msg)
        self.state_msg.header.stamp = msg.header.stamp
        self.state_msg.position = [out.tracking_error, out.torque, out.feed_forward,
                                   out.feedback, float(out.saturated), out.stiffness, 0.0]
        self.state_pub.publish(self.state_msg)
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
        """Real time: joint states older than ``state_timeout`` stop the torque."""
        if self.last_state_wall is None or self.stale:
            return
        if time.monotonic() - self.last_state_wall > self.state_timeout:
            self.stale = True
            self.command_msg.header.stamp = self.get_clock().now().to_msg()
            self.command_msg.effort = [0.0]
            self.command_pub.publish(self.command_msg)
            self.state_msg.position = [0.0] * (len(STATE_NAMES) - 1) + [1.0]
            self.state_pub.publish(self.state_msg)
            self.report_diagnostics('ERROR', f'joint states older than {self.state_timeout:g} '
                                    f's: torque command set to zero')

    def report_diagnostics(self, level, message):
        """Publish one status on /diagnostics."""
        self.diag_pub.publish(DiagnosticArray(
            header=self.command_msg.header, status=[diagnostic_status(
                'link_controller', 'vts', level, message,
                {'states': self.count, 'reference': self.reference.description})]))


def main(args=None):
    """Run the link controller (``ros2 run vts_control link_controller``)."""
    run_node(LinkControllerNode, args)


if __name__ == '__main__':
    main()
