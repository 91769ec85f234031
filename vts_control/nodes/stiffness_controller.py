"""
``stiffness_controller``: tune K_s to the antiresonance of the dominant tone (Figure 5).

Subscribes ``dominant_tone`` and ``joint_states``; answers every state with a
``bearing/command`` (slider force, stamped like the state) from a PID on the slider
position, with the time step taken from the stamps. Enabled (parameter ``enabled``, live,
or service ``~/enable``, std_srvs/SetBool, which sets that parameter): the setpoint is q_s,d
of the tone's K_s,d (:mod:`vts_control.core.stiffness_control`); disabled: it holds the
position it had when disabled. Publishes ``stiffness/state`` every ``state_every``-th state
(JointState, values in ``position``: ``desired_stiffness``, ``stiffness``, ``desired_length``,
``length``, ``tone_frequency``, ``saturated``, ``enabled``, ``fault``), reports on
``~/status``. A slider beyond its limits (:data:`~vts_control.core.supervisor.SLIDER_SPEC`)
faults: the slider holds where it is until ``~/reset``.
"""

import math

from rclpy.node import Node
from rclpy.parameter import Parameter
from rclpy.qos import QoSProfile
from sensor_msgs.msg import JointState
from std_srvs.srv import SetBool, Trigger
from vts_control.core.calibration import load_calibration
from vts_control.core.measurement import check_joint_state, StateRejected
from vts_control.core.parameters import MODEL_SPEC, ModelParameters, ROD_SPEC, RodParameters
from vts_control.core.stiffness_control import (
    MODES, PID_SPEC, PidGains, SliderPid, stiffness_target)
from vts_control.core.supervisor import SLIDER_SPEC, slider_violation, SliderLimits
from vts_control.core.tone_message import check_tone, ToneRejected
from vts_control.nodes import topics
from vts_control.nodes.guard import CallbackGuard
from vts_control.nodes.messages import JointStatePublisher, NANOSECONDS, subscribe_joint_states
from vts_control.nodes.ros_params import build, declare, LiveParameters
from vts_control.nodes.runner import run_node
from vts_control.nodes.source import StateSource

QOS = QoSProfile(depth=10)
STATE_NAMES = ['desired_stiffness', 'stiffness', 'desired_length', 'length', 'tone_frequency',
               'saturated', 'enabled', 'fault']


class StiffnessControllerNode(Node):
    """Thin wrapper: tone and state in, the core's target and PID, slider force out."""

    def __init__(self, **kwargs):
        """Declare the model, rod, mode and live gains; wire topics and services."""
        super().__init__('stiffness_controller', **kwargs)
        self.guard = CallbackGuard(self)
        live = LiveParameters(self)
        self.model = build(ModelParameters, self, 'model', MODEL_SPEC)
        self.rod = build(RodParameters, self, 'rod', ROD_SPEC)
        self.mode = declare(self, 'mode', 'antiresonance', f'one of {", ".join(MODES)}')
        if self.mode not in MODES:
            raise ValueError(f'parameter mode = {self.mode!r}: must be one of '
                             f'{", ".join(MODES)}')
        self.enabled = live.value('enabled', False, 'adapt the stiffness (the service '
                                  '~/enable sets this parameter)', self._set_enabled)
        calibration_file = declare(self, 'calibration_file', '',
                                   'YAML from vts calibrate ("" : use eq. (11))')
        self.calibration = load_calibration(calibration_file) if calibration_file else None
        self.min_confidence = live.value('min_confidence', 0.5, 'ignore tone estimates '
                                         'explaining less of the signal [0, 1]',
                                         lambda v: setattr(self, 'min_confidence', v),
                                         check=_check_share)
        self.pid = SliderPid(live.group('pid', PidGains, PID_SPEC, self._set_gains))
        self.limits = live.group('supervisor', SliderLimits, SLIDER_SPEC,
                                 lambda limits: setattr(self, 'limits', limits))
        self.state_every = max(1, declare(self, 'state_every', 10, 'publish stiffness/state '
                                          'every n-th state'))
        self.source = StateSource()
        self.target = self.tone = self.hold = self.last_stamp = None
        self.saturation, self.fault, self.count = '', '', 0
        self.command_pub = JointStatePublisher(self, topics.BEARING_COMMAND, ['bearing'], QOS)
        self.state_pub = JointStatePublisher(self, topics.STIFFNESS_STATE, STATE_NAMES, QOS)
        self.guard.subscribe_message(JointState, topics.DOMINANT_TONE, self.on_tone, 10)
        subscribe_joint_states(self, topics.JOINT_STATES, self.on_state, QOS)
        self.create_service(SetBool, '~/enable', self.guard.service(self.on_enable, 'enable'))
        self.create_service(Trigger, '~/reset', self.guard.service(self.on_reset, 'reset'))

    # --- parameters and services ------------------------------------------------------
    def _set_gains(self, gains):
        self.pid.gains = gains

    def _set_enabled(self, enabled):
        self.enabled = bool(enabled)
        if not self.enabled:
            self.hold = None          # re-latched from the next measurement
        self.guard.say('adapting' if self.enabled else 'holding the current position')

    def on_enable(self, request, response):
        """Service ``~/enable``: set the ``enabled`` parameter (the parameter is the truth)."""
        result = self.set_parameters([Parameter('enabled', value=bool(request.data))])[0]
        response.success = result.successful
        response.message = ((('adapting' if request.data else 'holding the current position')
                             if result.successful else result.reason))
        return response

    def on_reset(self, request, response):
        """Service ``~/reset``: leave a slider fault; hold the measured position."""
        response.success = bool(self.fault)
        response.message = ('fault cleared: holding the measured position' if self.fault
                            else 'not in fault')
        self.fault, self.hold = '', None
        self.guard.say(f'reset: {response.message}')
        return response

    # --- messages ---------------------------------------------------------------------
    def on_tone(self, msg):
        """Take a valid, confident estimate and compute the stiffness target."""
        try:
            tone, confidence = check_tone(msg.name, msg.position)
        except ToneRejected as error:
            self.guard.reject(topics.DOMINANT_TONE, f'{error}; keeping the last target')
            return
        if tone is None or confidence < self.min_confidence:
            return
        self.tone = tone
        self.target = stiffness_target(tone, self.model, self.rod, self.mode, self.calibration)
        if self.target.saturation != self.saturation:
            self.saturation = self.target.saturation
            self.guard.report(f'tone {tone.frequency:.3f} Hz: stiffness limited '
                              f'({self.saturation}) to {self.target.stiffness:.1f} N*m/rad'
                              if self.saturation else f'tone {tone.frequency:.3f} Hz: target '
                              f'back within the rod range')

    def on_state(self, msg):
        """Answer one joint state with the slider force."""
        try:
            measured = check_joint_state(msg.name, msg.position, msg.velocity, msg.effort,
                                         (self.rod.min_active_length,
                                          self.rod.max_active_length), need_torque=False)
        except StateRejected as error:
            self.guard.reject(topics.JOINT_STATES, str(error))
            return
        refusal = self.source.check(msg.stamp_ns, measured)
        if refusal:
            self.guard.reject(topics.JOINT_STATES, refusal)
            return
        if self.source.restarted:             # a rebooted driver: hold where the slider is
            self.last_stamp = self.hold = None
        position = measured.bearing
        dt = None if self.last_stamp is None else (msg.stamp_ns - self.last_stamp) / NANOSECONDS
        self.last_stamp = msg.stamp_ns
        if self.hold is None:
            self.hold = position
            self.pid.reset(position)
        adapting = self.enabled and self.target is not None and not self.fault
        setpoint = self.target.length if adapting else self.hold
        force, saturated = self.pid.update(setpoint, position, dt)
        if not self.fault:
            reason = slider_violation(self.limits, self.pid.setpoint - position,
                                      measured.bearing_velocity)
            if reason:
                self.fault, self.hold = reason, position
                self.pid.reset(position)
                self.guard.report(f'FAULT: {reason}; the slider holds where it is; call '
                                  f'~/reset')
        self.command_pub.publish(msg.stamp_ns, effort=(force,))
        self.count += 1
        if self.count % self.state_every == 0 and self.state_pub.listened():
            k = self.rod.torsional_rigidity
            self.state_pub.publish(msg.stamp_ns, (
                k / setpoint, k / position, setpoint, position,
                self.tone.frequency if self.tone else math.nan,
                float(saturated or bool(self.saturation)), float(self.enabled),
                float(bool(self.fault))))


def _check_share(value):
    if not 0.0 <= value <= 1.0:
        raise ValueError(f'min_confidence = {value!r}: allowed range is [0, 1]')


def main(args=None):
    """Run the stiffness controller (``ros2 run vts_control stiffness_controller``)."""
    run_node(StiffnessControllerNode, args)


if __name__ == '__main__':
    main()
