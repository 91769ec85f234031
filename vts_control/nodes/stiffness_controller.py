"""
``stiffness_controller``: tune K_s to the antiresonance of the dominant tone (Figure 5).

Subscribes ``dominant_tone``, the link controller's preview (``link_plan``, ``link_plan/tones``)
and ``joint_states``; answers the first state of every ``command_period`` with a
``bearing/command`` (bearing force, stamped like the state) from the bearing PID, with the
time step taken from the stamps (lock-step answers the states between with that force, as
the simulator holds it in real time, so its figures are real time's). Enabled
(parameter ``enabled``, live, or service ``~/enable``, std_srvs/SetBool, which sets that
parameter): the :class:`~vts_control.core.stiffness_schedule.StiffnessScheduler` commits a
target of eq. (2) only when the move pays, and schedules the move ahead of a previewed
motion so the bearing arrives when it takes over; disabled: the bearing holds the position it
had when disabled. Publishes ``stiffness/state`` every ``state_every``-th force (JointState,
``position`` = :data:`STATE_NAMES`) and its decisions on ``~/status``. Tones and the
preview come in through :mod:`.stiffness_inputs`. A bearing beyond its
limits (:data:`~vts_control.core.supervisor.BEARING_LIMIT_SPEC`) faults: it holds where it
is until ``~/reset``.
"""

import math

from rcl_interfaces.msg import FloatingPointRange
from rclpy.node import Node
from rclpy.parameter import Parameter
from rclpy.qos import QoSProfile
from sensor_msgs.msg import JointState
from std_srvs.srv import SetBool, Trigger
from trajectory_msgs.msg import JointTrajectory
from vts_control.core.calibration import load_calibration
from vts_control.core.move_cost import MOVE_SPEC, MovePolicy, MoveSettings
from vts_control.core.parameters import MODEL_SPEC, ModelParameters, ROD_SPEC, RodParameters
from vts_control.core.preview import PREVIEW_SPEC, PreviewLimits
from vts_control.core.stiffness_control import MODES, PID_SPEC, PidGains
from vts_control.core.stiffness_schedule import (
    BEARING_GAINS, SCHEDULE_SPEC, ScheduleSettings, StiffnessScheduler)
from vts_control.core.supervisor import BEARING_LIMIT_SPEC, bearing_violation, BearingLimits
from vts_control.nodes import topics
from vts_control.nodes.guard import CallbackGuard
from vts_control.nodes.messages import (
    checked_joint_state, JointStatePublisher, NANOSECONDS, subscribe_joint_states)
from vts_control.nodes.ros_params import build, declare, LiveParameters
from vts_control.nodes.runner import run_node
from vts_control.nodes.source import StateSource
from vts_control.nodes.stiffness_inputs import StiffnessInputs
from vts_control.nodes.tone_gate import ToneGate

QOS = QoSProfile(depth=10)
STATE_NAMES = ['desired_stiffness', 'stiffness', 'desired_bearing_position', 'bearing_position',
               'tone_frequency', 'saturated', 'enabled', 'fault']


class StiffnessControllerNode(StiffnessInputs, Node):
    """Thin wrapper: tones, preview and states in, the scheduler and PID, bearing force out."""

    def __init__(self, **kwargs):
        """Declare the model, rod, mode and live settings; wire topics and services."""
        super().__init__('stiffness_controller', **kwargs)
        self.guard = CallbackGuard(self)
        self.live = live = LiveParameters(self)
        self.model = build(ModelParameters, self, 'model', MODEL_SPEC)
        self.rod = build(RodParameters, self, 'rod', ROD_SPEC)
        mode = declare(self, 'mode', 'antiresonance', f'one of {", ".join(MODES)}')
        if mode not in MODES:
            raise ValueError(f'parameter mode = {mode!r}: must be one of {", ".join(MODES)}')
        calibration_file = declare(self, 'calibration_file', '',
                                   'YAML from vts calibrate ("" : use eq. (11))')
        calibration = load_calibration(calibration_file) if calibration_file else None
        self.enabled = live.value('enabled', False, 'adapt the stiffness (the service '
                                  '~/enable sets this parameter)', self._set_enabled)
        self.use_preview = live.value('preview', True, 'schedule the bearing ahead of the '
                                      'motion the link controller announces (link_plan)',
                                      lambda v: setattr(self, 'use_preview', bool(v)))
        gains = live.group('pid', PidGains, PID_SPEC, self._set_gains, defaults=BEARING_GAINS,
                           extra={'velocity_feed_forward': (
                               BEARING_GAINS.velocity_feed_forward,
                               'PID derivative on the velocity error of the setpoint profile')})
        moves = live.group('move', MoveSettings, MOVE_SPEC, self._set_moves)
        self.scheduler = StiffnessScheduler(
            self.model, self.rod, mode, calibration, MovePolicy(
                self.model, self.rod, settings=moves, mode=mode),
            gains, settings=live.group('schedule', ScheduleSettings, SCHEDULE_SPEC,
                                       self._set_schedule),
            limits=build(PreviewLimits, self, 'preview', PREVIEW_SPEC))
        self.limits = live.group('supervisor', BearingLimits, BEARING_LIMIT_SPEC,
                                 lambda limits: setattr(self, 'limits', limits))
        self.state_every = max(1, declare(self, 'state_every', 10, 'publish stiffness/state '
                                          'every n-th new force'))
        self.gate = ToneGate(self, self.answer, declare(
            self, 'tone_latency', 0.05, 'lock-step: a state at t is answered once the estimate '
            'stamped t - this has come (one estimator update period) [s]'))
        self.command_period = int(round(NANOSECONDS * declare(
            self, 'command_period', 0.005, 'a new force for the first state of every ... s of '
            'stamps (the bearing loop is slow); lock-step answers the states between with '
            'it, as real time holds it [s]',
            floating_point_range=[FloatingPointRange(from_value=1e-4, to_value=0.05)])))
        self.source = StateSource(gap_limit=2.0 * self.command_period / NANOSECONDS)
        self.command_bin = self.force = self.hold = self.last_stamp = None
        self.fault, self.count, self.fault_stamp = '', 0, None    # the fault: why, when
        self.command_pub = JointStatePublisher(self, topics.BEARING_COMMAND, ['bearing'], QOS)
        self.state_pub = JointStatePublisher(self, topics.STIFFNESS_STATE, STATE_NAMES, QOS)
        self.guard.subscribe_message(JointState, topics.DOMINANT_TONE, self.on_tone, 10)
        self.guard.subscribe_message(JointState, topics.LINK_PLAN_TONES, self.on_plan_tones, 10)
        self.guard.subscribe(JointTrajectory, topics.LINK_PLAN, self.on_plan_points, 10)
        subscribe_joint_states(self, topics.JOINT_STATES, self.on_state, QOS,  # a tick does
                               skip_when_busy=True)            # not wait (fast_path)
        self.create_service(SetBool, '~/enable', self.guard.service(self.on_enable, 'enable'))
        self.create_service(Trigger, '~/reset', self.guard.service(self.on_reset, 'reset'))

    # --- parameters and services ------------------------------------------------------
    def _set_gains(self, gains):
        self.scheduler.set_gains(gains)

    def _set_moves(self, moves):
        self.scheduler.policy.horizon = moves.horizon
        self.scheduler.policy.significance = moves.significance

    def _set_schedule(self, settings):
        self.scheduler.settings = settings

    def _set_enabled(self, enabled):
        self.enabled = bool(enabled)
        self.hold = None             # disabled: hold the position of the next state
        self.guard.say('adapting' if self.enabled else 'holding the current position')

    def on_enable(self, request, response):
        """Service ``~/enable``: set the ``enabled`` parameter (the parameter is the truth)."""
        result = self.set_parameters([Parameter('enabled', value=bool(request.data))])[0]
        response.success = result.successful
        response.message = ((('adapting' if request.data else 'holding the current position')
                             if result.successful else result.reason))
        return response

    def on_reset(self, request, response):
        """
        Service ``~/reset``: leave a bearing fault; hold the measured position.

        The target the bearing ran away toward is dropped: the next tone estimate or preview
        decides again whether a move pays.
        """
        response.success = bool(self.fault)
        response.message = ('fault cleared: holding the measured position' if self.fault
                            else 'not in fault')
        if self.fault:
            self.scheduler.release()
        self.fault, self.hold = '', None
        self.guard.say(f'reset: {response.message}')
        return response

    # --- states -----------------------------------------------------------------------
    def on_state(self, msg):
        """Take one joint state: answer it now, or once its estimate came (lock-step)."""
        if not self.gate.clock_watch.lockstep and (
                msg.stamp_ns // self.command_period == self.command_bin):
            return                               # real time: the first of each period only
        self.gate.offer(msg)

    def answer(self, msg):
        """Answer a state: a new force for the first of each ``command_period``, else the last."""
        bin_ = msg.stamp_ns // self.command_period
        if bin_ == self.command_bin and self.force is not None:     # lock-step only
            self.command_pub.publish(msg.stamp_ns, effort=(self.force,))
            return
        measured = checked_joint_state(self, msg, self.rod, need_torque=False)
        if measured is None:
            return
        refusal = self.source.check(msg.stamp_ns, measured)
        if refusal:
            self.guard.reject(topics.JOINT_STATES, refusal)
            return
        self.command_bin = bin_          # a good state answers its bin (a refused one did not)
        if self.source.restarted:             # a rebooted driver: hold where the bearing is
            self.last_stamp = self.hold = self.force = None
        position, scheduler = measured.bearing, self.scheduler
        dt = None if self.last_stamp is None else (msg.stamp_ns - self.last_stamp) / NANOSECONDS
        self.last_stamp = msg.stamp_ns
        adapting = self.enabled and not self.fault
        if self.hold is None:
            self.hold = position
            scheduler.pid.reset(position)
            scheduler.position = None          # the scheduler re-latches its hold too
        twist = measured.drive - measured.link
        if adapting:
            force, saturated = scheduler.command(msg.stamp_ns / NANOSECONDS, position, dt, twist)
            setpoint = scheduler.setpoint(msg.stamp_ns / NANOSECONDS)
        else:
            setpoint = self.hold
            force, saturated = scheduler.pid.update(setpoint, position, dt,
                                                    scheduler.push(position, twist))
        if not self.fault:
            reason = bearing_violation(self.limits, scheduler.pid.setpoint - position,
                                       measured.bearing_velocity)
            if reason:           # this state's answer is the hold already
                self.fault, self.hold, self.fault_stamp = reason, position, msg.stamp_ns
                scheduler.pid.reset(position)
                setpoint = position
                force, saturated = scheduler.pid.update(setpoint, position, dt,
                                                        scheduler.push(position, twist))
                self.guard.report(f'FAULT: {reason}; the bearing holds where it is; call '
                                  f'~/reset')
        self.force = force
        self.command_pub.publish(msg.stamp_ns, effort=(force,))
        self.guard.slack.answered()        # the helpers may take the GIL now
        self.count += 1
        if self.count % self.state_every == 0 and self.state_pub.listened(msg.stamp_ns):
            stiffness, tone = scheduler.map.stiffness, scheduler.tone
            self.state_pub.publish(msg.stamp_ns, (
                stiffness(setpoint), stiffness(position), setpoint, position,
                tone.frequency if tone else math.nan, float(saturated), float(self.enabled),
                float(bool(self.fault))))


def main(args=None):
    """Run the stiffness controller (``ros2 run vts_control stiffness_controller``)."""
    run_node(StiffnessControllerNode, args)


if __name__ == '__main__':
    main()
