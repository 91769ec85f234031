"""
``link_controller``: feedback linearization of the link with friction feed-forward.

Subscribes ``joint_states`` and, from its first state on, the trajectory commands
``trajectory`` (trajectory_msgs/JointTrajectory, joint ``link``; a non-zero header stamp is
its start time) and ``trajectory/multisine`` (std_msgs/String, YAML/JSON); in real time its
intake process subscribes to those (:mod:`vts_control.nodes.trajectory_intake`). Answers
every state with ``drive/command`` stamped with the state's time, publishes
``link_reference`` (the first state of every 5 ms of stamps), ``~/state``, ``/diagnostics``,
answers each command on ``~/status`` and echoes the accepted one on ``~/accepted``
(latched; ``vts up`` hands it to a restarted controller in the ``resume_file`` parameter,
:mod:`vts_control.nodes.resume`). Service ``~/reset`` (std_srvs/Trigger) clears a fault.
The control law is :mod:`vts_control.core.link_control`; the safety rules
:mod:`vts_control.core.supervisor`. Every state is checked at the edge
(:mod:`vts_control.core.measurement`) and must come from the one source
(:mod:`vts_control.nodes.source`) before it reaches the control law. A start (the first
state, a restart) continues the measured motion, fitted again over the next states
(:mod:`vts_control.core.entry_window`); watchdogs, diagnostics and ``~/reset`` are
:mod:`vts_control.nodes.link_health`.
"""

import time

from diagnostic_msgs.msg import DiagnosticArray
from rcl_interfaces.msg import FloatingPointRange
from rclpy.clock import Clock, ClockType
from rclpy.node import Node
from rclpy.qos import QoSProfile
from std_srvs.srv import Trigger
from vts_control.core.entry_pieces import stop_weights
from vts_control.core.entry_window import EntryWindow
from vts_control.core.gains import GAIN_SPEC, LinkControlGains, MODES
from vts_control.core.link_control import LinkController
from vts_control.core.parameters import MODEL_SPEC, ModelParameters, ROD_SPEC, RodParameters
from vts_control.core.reference_generator import ReferenceGenerator
from vts_control.core.rod import stiffness_from_length
from vts_control.core.supervisor import FAULT, LIMIT_SPEC, Supervisor, SupervisorLimits
from vts_control.core.trajectory_commands import CommandLimits
from vts_control.nodes import topics
from vts_control.nodes.gain_updates import GainUpdates
from vts_control.nodes.guard import CallbackGuard
from vts_control.nodes.link_health import LinkHealth
from vts_control.nodes.messages import (
    checked_joint_state, JointStatePublisher, NANOSECONDS, subscribe_joint_states)
from vts_control.nodes.plan_publisher import PlanPublisher
from vts_control.nodes.ros_params import build, declare, LiveParameters
from vts_control.nodes.runner import run_node
from vts_control.nodes.source import StateSource
from vts_control.nodes.trajectory_intake import TrajectoryIntake

QOS = QoSProfile(depth=10)
STATE_NAMES = ['tracking_error', 'torque', 'torque_feed_forward', 'torque_feedback',
               'saturated', 'stiffness', 'stale', 'mode', 'reentered']
MODE_VALUES = {'hold': 0.0, 'run': 1.0, 'fault': 2.0}     # ~/state 'mode'


class LinkControllerNode(LinkHealth, Node):
    """Thin wrapper: parameters and messages in, the core's control law, commands out."""

    def __init__(self, **kwargs):
        """Declare parameters (nominal model, rod, live gains and limits), wire the topics."""
        super().__init__('link_controller', **kwargs)
        self.guard = CallbackGuard(self)
        self.live = live = LiveParameters(self)
        self.model = build(ModelParameters, self, 'model', MODEL_SPEC)
        self.rod = build(RodParameters, self, 'rod', ROD_SPEC)
        self.delay = declare(self, 'command_delay', 1e-3, 'latency from a state to its '
                             'command taking effect, compensated by the controller [s]')
        self.controller = self.now = None
        self.gain_updates = updates = GainUpdates(self)   # checked off the path in real time
        gains = live.group('gains', LinkControlGains, GAIN_SPEC, updates.post_set,
                           check=updates.on_set, extra={'mode': (
                               'observer', f'control law: one of {", ".join(MODES)}')})
        self.controller = LinkController(self.model, self.rod, gains, self.delay,
                                         updates.schedule, checked=True)
        self.supervisor = Supervisor(live.group('supervisor', SupervisorLimits, LIMIT_SPEC,
                                                self._set_limits))
        self.reference = ReferenceGenerator(live.value(
            'ramp', 1.0, 'default blend-in time of commands [s]', self._set_ramp,
            floating_point_range=[FloatingPointRange(from_value=0.0, to_value=60.0)]),
            stop_weights=stop_weights(self.model, self.rod))
        self.limits = CommandLimits(default_ramp=self.reference.default_ramp)
        self.state_timeout = live.value(
            'state_timeout', 0.1, 'joint states older than this are an ERROR (the drive '
            'watchdog stops the torque) [s, wall, real time]',
            lambda v: setattr(self, 'state_timeout', v),
            floating_point_range=[FloatingPointRange(from_value=1e-3, to_value=10.0)])
        self.reference_period = int(round(NANOSECONDS * declare(
            self, 'reference_period', 0.005, 'publish link_reference for the first state of '
            'each ... s of stamps (the estimator resamples at 200 Hz)',
            floating_point_range=[FloatingPointRange(from_value=1e-4, to_value=1.0)])))
        self.reference_bin = None
        self.state_every = max(1, declare(self, 'state_every', 10, 'publish ~/state every '
                                          'n-th state'))
        self.source = StateSource(gains.gap_limit, declare(
            self, 'source.max_jump', 0.02, 'largest position step between consecutive states '
            'within gains.gap_limit [rad]'))
        self.command_pub = JointStatePublisher(self, topics.DRIVE_COMMAND, ['drive'], QOS)
        self.reference_pub = JointStatePublisher(self, topics.LINK_REFERENCE, ['link'], QOS)
        self.state_pub = JointStatePublisher(self, '~/state', STATE_NAMES, QOS)
        self.diag_pub = self.create_publisher(DiagnosticArray, topics.DIAGNOSTICS, 10)
        self.counts = dict.fromkeys(('states', 'reentries', 'stale'), 0)
        self.compute_max = 0.0         # s, the longest answer since the last diagnostics
        self.last_stamp = 0
        self.last_state_wall = None
        self.pending = []
        self.entry = None              # the states after a start (EntryWindow)
        self.stale = False
        self.intruders = []
        self.clock_watch = self.guard.clock_watch
        self.intake = TrajectoryIntake(self, self.limits, self.apply, self.guard.answer,
                                       self.clock_watch.refresh)
        self.clock_watch.add_listener(self.intake.set_inline)
        self.plan = PlanPublisher(self, self.intake.run_off_path)
        self.intake.resume(declare(self, 'resume_file', '', 'a command to continue from the '
                                   'first state (vts up writes it for a restart; empty: none)'))
        subscribe_joint_states(self, topics.JOINT_STATES, self.on_state, QOS)
        self.create_service(Trigger, '~/reset', self.guard.service(self.on_reset, 'reset'))
        steady = Clock(clock_type=ClockType.STEADY_TIME)
        self.create_timer(0.05, self.guard.wrap(self.check_stale, 'stale check'), clock=steady)
        self.create_timer(0.5, self.guard.wrap(self.check_sources, 'source check'),
                          clock=steady)

    # --- parameters -------------------------------------------------------------------
    def _set_limits(self, limits):
        self.supervisor.limits = limits

    def _set_ramp(self, ramp):
        self.reference.default_ramp = ramp
        self.limits = CommandLimits(default_ramp=ramp)
        self.intake.set_limits(self.limits)

    # --- states -----------------------------------------------------------------------
    def on_state(self, msg):
        """Check one joint state, then compute and publish its drive command."""
        topic = topics.JOINT_STATES
        measured = checked_joint_state(self, msg, self.rod)
        if measured is None:
            return
        refusal = self.source.check(msg.stamp_ns, measured)
        if refusal:
            self.guard.reject(topic, refusal)
            return
        if self.source.restarted:
            self.new_session(msg.stamp_ns)
        self.last_state_wall = time.monotonic()
        if self.stale:
            self.stale = False
            self.report_diagnostics('OK', 'joint states are fresh again')
        t = msg.stamp_ns / NANOSECONDS
        if self.now is None:
            self.clock_watch.refresh()        # lock-step or not, known before the first answer
            self.intake.start()
        self.now, self.last_stamp = t, msg.stamp_ns
        began = time.perf_counter()
        self.control(t, msg.stamp_ns, measured)
        self.compute_max = max(self.compute_max, time.perf_counter() - began)

    def control(self, t, stamp_ns, measured):
        """Supervise, re-enter after a gap, run the control law (or the hold); publish."""
        supervisor, reference = self.supervisor, self.reference
        mode_before = supervisor.mode
        # a gap longer than the controller bridges: its observer starts again from this state,
        # and the reference re-enters from the measured motion (before the limits judge it)
        reentered = supervisor.gap(t, self.controller.gains.gap_limit)
        if reentered:
            motion = self.controller.entry_motion(t, measured)
            self.entry = None if reference.started else EntryWindow(t, measured)
            if reference.started:
                stiffness = float(stiffness_from_length(measured.bearing, self.rod))
                reference.reenter(motion, t, stop_weights(self.model, self.rod, stiffness))
            else:
                reference.start(motion, t)
            self.counts['reentries'] += 1
        elif self.entry is not None and self.entry.add(t, measured):
            reference.restart(self.entry.motion(self.model, self.rod), t)   # a better start
            self.entry = None
        pending, self.pending = self.pending, []     # apply() may queue again: not forever
        for command, what in pending:
            self.apply(command, what)
        self.intake.poll()
        self.gain_updates.poll()
        self.plan.tick(reference.commanded_piece(), t)
        commanded = reference.commanded(t)
        desired = reference.derivatives(t)
        supervisor.judge(t, measured.link, measured.link_velocity, desired[0] - measured.link)
        if supervisor.mode == FAULT:
            out = self.controller.hold(t, measured)
            news = self.controller.fault_hold.take_news()
            if news:
                self.guard.report(news)
        else:
            out = self.controller.command(t, reference.derivatives, measured)
        self.command_pub.publish(stamp_ns, effort=(out.torque,))
        self.guard.slack.answered()        # the helpers may take the GIL now
        self.counts['states'] += 1
        count = self.counts['states']
        bin_ = stamp_ns // self.reference_period
        if bin_ != self.reference_bin and self.reference_pub.listened(stamp_ns):
            self.reference_bin = bin_
            self.reference_pub.publish(stamp_ns, (commanded[0],), (commanded[1],),
                                       (commanded[2],))
        if (count % self.state_every == 0 or supervisor.mode != mode_before) and (
                self.state_pub.listened(stamp_ns)):
            self.state_pub.publish(stamp_ns, (
                out.tracking_error, out.torque, out.feed_forward, out.feedback,
                float(out.saturated), out.stiffness, 0.0, MODE_VALUES[supervisor.mode],
                float(reentered)))
        if supervisor.mode != mode_before:
            self.on_mode_change(mode_before)
        elif count % 1000 == 0:
            self.report_diagnostics(*self.level())

    # --- commands ---------------------------------------------------------------------
    def apply(self, command, what):
        """Blend into a validated command (refused in fault; queued before the first state)."""
        refusal = self.supervisor.accepts()
        if refusal:
            self.guard.answer(False, f'{what}: {refusal}')
            return
        if self.now is None or not self.reference.started:
            self.pending.append((command, what))
            self.guard.answer(True, f'{what} (queued until the first joint state)')
            return
        start = self.reference.apply(command, self.now)
        self.supervisor.command_accepted()
        self.intake.echo(command, start)
        self.plan.accepted(command, start, self.reference.piece, self.now)
        multisine = getattr(command, 'multisine', None)
        self.controller.set_harmonics([c.frequency for c in multisine.components]
                                      if multisine is not None else [])
        self.guard.answer(True, what)

    def destroy_node(self):
        """Stop the parsing worker."""
        self.intake.close()
        return super().destroy_node()


def main(args=None):
    """Run the link controller (``ros2 run vts_control link_controller``)."""
    run_node(LinkControllerNode, args)


if __name__ == '__main__':
    main()
