"""
``stiffness_controller``: tune K_s to the antiresonance of the dominant tone (Figure 5).

Subscribes ``/vts/dominant_tone`` and ``/vts/joint_states``; answers every state with a
``/vts/bearing/command`` (slider force, stamped like the state) from a PID on the slider
position. Enabled (service ``~/enable``, std_srvs/SetBool): the setpoint is q_s,d of the
tone's K_s,d (:mod:`vts_control.core.stiffness_control`); disabled: it holds the position it
had when disabled. Publishes ``/vts/stiffness/state`` (JointState, values in ``position``:
``desired_stiffness``, ``stiffness``, ``desired_length``, ``length``, ``tone_frequency``,
``saturated``, ``enabled``) and every saturation change on ``~/status``.
"""

import math

from rclpy.node import Node
from rclpy.qos import QoSProfile
from sensor_msgs.msg import JointState
from std_msgs.msg import String
from std_srvs.srv import SetBool
from vts_control.core.calibration import load_calibration
from vts_control.core.parameters import MODEL_SPEC, ModelParameters, ROD_SPEC, RodParameters
from vts_control.core.stiffness_control import (
    MODES, PidGains, SliderPid, stiffness_target)
from vts_control.core.tone_estimation import Tone
from vts_control.nodes import topics
from vts_control.nodes.guard import CallbackGuard
from vts_control.nodes.messages import JointStatePublisher, subscribe_joint_states
from vts_control.nodes.ros_params import build, declare
from vts_control.nodes.runner import run_node

QOS = QoSProfile(depth=10)
STATE_NAMES = ['desired_stiffness', 'stiffness', 'desired_length', 'length', 'tone_frequency',
               'saturated', 'enabled']


class StiffnessControllerNode(Node):
    """Thin wrapper: tone and state in, the core's target and PID, slider force out."""

    def __init__(self, **kwargs):
        """Declare the model, rod, mode and PID gains; wire topics and the service."""
        super().__init__('stiffness_controller', **kwargs)
        self.guard = CallbackGuard(self)
        self.status_pub = self.guard.status_pub
        self.model = build(ModelParameters, self, 'model', MODEL_SPEC)
        self.rod = build(RodParameters, self, 'rod', ROD_SPEC)
        self.mode = declare(self, 'mode', 'antiresonance', f'one of {", ".join(MODES)}')
        if self.mode not in MODES:
            raise ValueError(f'parameter mode = {self.mode!r}: must be one of '
                             f'{", ".join(MODES)}')
        self.enabled = declare(self, 'enabled', False, 'adapt the stiffness from the start',
                               read_only=False)
        calibration_file = declare(self, 'calibration_file', '',
                                   'YAML from vts calibrate ("" : use eq. (11))')
        self.calibration = load_calibration(calibration_file) if calibration_file else None
        self.min_confidence = declare(self, 'min_confidence', 0.5,
                                      'ignore tone estimates explaining less of the signal')
        gains = PidGains(**{name: declare(self, f'pid.{name}', float(getattr(PidGains, name)),
                                          f'slider PID {name}')
                            for name in ('kp', 'ki', 'kd', 'output_limit', 'rate_limit',
                                         'derivative_filter')})
        for name, value in vars(gains).items():
            if not (math.isfinite(value) and value >= 0.0):
                raise ValueError(f'parameter pid.{name} = {value!r}: must be finite and >= 0')
        self.pid = SliderPid(gains, declare(self, 'control_period', 1e-3,
                                            'period of /vts/joint_states [s]'))
        self.target = None
        self.tone = None
        self.hold = None
        self.saturation = ''
        self.command_pub = JointStatePublisher(self, topics.BEARING_COMMAND, ['bearing'], QOS)
        self.state_pub = JointStatePublisher(self, topics.STIFFNESS_STATE, STATE_NAMES, QOS)
        self.guard.subscribe_message(JointState, topics.DOMINANT_TONE, self.on_tone, 10)
        subscribe_joint_states(self, topics.JOINT_STATES, self.on_state, QOS)
        self.create_service(SetBool, '~/enable', self.guard.service(self.on_enable))

    def on_tone(self, msg):
        """Take a valid, confident estimate and compute the stiffness target."""
        values = dict(zip(msg.name, msg.position))
        if values.get('valid', 0.0) < 0.5 or values.get('confidence', 0.0) < self.min_confidence:
            return
        self.tone = Tone(values['frequency'], values['amplitude'], values['phase'],
                         values['power_share'])
        self.target = stiffness_target(self.tone, self.model, self.rod, self.mode,
                                       self.calibration)
        if self.target.saturation != self.saturation:
            self.saturation = self.target.saturation
            text = (f'tone {self.tone.frequency:.3f} Hz: stiffness limited '
                    f'({self.saturation}) to {self.target.stiffness:.1f} N*m/rad'
                    if self.saturation else
                    f'tone {self.tone.frequency:.3f} Hz: target back within the rod range')
            self.get_logger().warn(text)
            self.status_pub.publish(String(data=text))

    def on_enable(self, request, response):
        """Enable adaptation, or disable it and hold the current slider position."""
        self.enabled = bool(request.data)
        if not self.enabled:
            self.hold = None          # re-latched from the next measurement
        response.success = True
        response.message = 'adapting' if self.enabled else 'holding the current position'
        self.get_logger().info(response.message)
        return response

    def on_state(self, msg):
        """Answer one joint state with the slider force."""
        try:
            i = list(msg.name).index('bearing')
            position = msg.position[i]
        except (ValueError, IndexError):
            return
        if self.hold is None:
            self.hold = position
            self.pid.reset(position)
        setpoint = (self.target.length if self.enabled and self.target is not None
                    else self.hold)
        force, saturated = self.pid.update(setpoint, position)
        self.command_pub.publish(msg.stamp_ns, effort=(force,))
        desired = self.rod.torsional_rigidity / setpoint
        self.state_pub.publish(msg.stamp_ns, (
            desired, self.rod.torsional_rigidity / position, setpoint, position,
            self.tone.frequency if self.tone else math.nan,
            float(saturated or bool(self.saturation)), float(self.enabled)))


def main(args=None):
    """Run the stiffness controller (``ros2 run vts_control stiffness_controller``)."""
    run_node(StiffnessControllerNode, args)


if __name__ == '__main__':
    main()
