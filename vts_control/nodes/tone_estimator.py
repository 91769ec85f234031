"""
``tone_estimator``: the dominant tone of the desired link trajectory, over a sliding window.

Subscribes ``/vts/link_reference`` (q_l,d in ``position[0]``); keeps every ``decimation``-th
sample in a window of ``window`` seconds and, every ``update_period`` seconds of samples
(counted, so lock-step runs repeat exactly), publishes ``/vts/dominant_tone``
(sensor_msgs/JointState, values in ``position``: ``frequency`` Hz, ``amplitude`` rad, ``phase``
rad, ``power_share``, ``confidence``, ``valid`` 0/1) and, when the estimate changes status, a
line on ``~/status``. The estimator is :mod:`vts_control.core.tone_estimation`.
"""

from collections import deque
import math
import time

from rclpy.node import Node
from rclpy.qos import QoSProfile
from sensor_msgs.msg import JointState
from vts_control.core.tone_estimation import ToneEstimator
from vts_control.nodes import topics
from vts_control.nodes.guard import CallbackGuard
from vts_control.nodes.messages import stamp_from_ns, subscribe_joint_states
from vts_control.nodes.ros_params import declare
from vts_control.nodes.runner import run_node

SILENCE_S = 0.5        # after this long without samples, older stamps start afresh
TONE_NAMES = ['frequency', 'amplitude', 'phase', 'power_share', 'confidence', 'valid']


class ToneEstimatorNode(Node):
    """Thin wrapper around :class:`~vts_control.core.tone_estimation.ToneEstimator`."""

    def __init__(self, **kwargs):
        """Declare window, rate and band; subscribe to the reference."""
        super().__init__('tone_estimator', **kwargs)
        self.guard = CallbackGuard(self)
        rate = declare(self, 'sample_rate', 200.0, 'rate of link_reference [Hz]')
        self.decimation = max(1, int(declare(self, 'decimation', 1,
                                             'keep every n-th reference sample')))
        window = declare(self, 'window', 4.0, 'sliding window length [s]')
        update = declare(self, 'update_period', 0.05, 'estimate every ... s of samples')
        for name, value in (('sample_rate', rate), ('window', window),
                            ('update_period', update)):
            if not (math.isfinite(value) and value > 0):
                raise ValueError(f'parameter {name} = {value!r}: must be > 0')
        stored_rate = rate / self.decimation
        self.estimator = ToneEstimator(
            stored_rate, int(round(window * stored_rate)),
            min_frequency=declare(self, 'min_frequency', 0.2, 'lowest tone searched [Hz]'),
            max_frequency=declare(self, 'max_frequency', 20.0, 'highest tone searched [Hz]'),
            hysteresis=declare(self, 'hysteresis', 0.2,
                               'keep the current tone until another has 1 + h its power'))
        self.samples = deque(maxlen=self.estimator.window)
        self.every = max(1, int(round(update * rate)))
        self.count = 0
        self.last_stamp = None
        self.last_status = None
        self.tone_pub = self.create_publisher(JointState, topics.DOMINANT_TONE, 10)
        self.msg = JointState(name=TONE_NAMES)
        subscribe_joint_states(self, topics.LINK_REFERENCE, self.on_reference,
                               QoSProfile(depth=100))

    def on_reference(self, msg):
        """Store the sample; every ``update_period`` of samples publish an estimate."""
        if list(msg.name) != ['link'] or len(msg.position) != 1 or not abs(
                msg.position[0]) <= math.pi:
            self.guard.reject(topics.LINK_REFERENCE, f'expected one link position within '
                              f'+-pi rad, got name = {list(msg.name)!r}, position = '
                              f'{list(msg.position)!r}')
            return
        wall = time.monotonic()
        if self.last_stamp is not None and msg.stamp_ns <= self.last_stamp:
            if wall - self.last_wall <= SILENCE_S:
                self.guard.reject(topics.LINK_REFERENCE, f'stamp {msg.stamp_ns * 1e-9:.6f} s '
                                  f'is not newer than the last sample (a second publisher?)')
                return
            self.samples.clear()              # the reference restarted: a new window
        self.last_stamp, self.last_wall = msg.stamp_ns, wall
        self.count += 1
        if self.count % self.decimation == 0:
            self.samples.append(msg.position[0])
        if self.count % self.every:
            return
        estimate = self.estimator.estimate(self.samples)
        tone = estimate.tone
        self.msg.header.stamp = stamp_from_ns(msg.stamp_ns)
        self.msg.position = ([tone.frequency, tone.amplitude, tone.phase, tone.power_share,
                              estimate.confidence, 1.0] if tone is not None
                             else [math.nan, math.nan, math.nan, 0.0, 0.0, 0.0])
        self.tone_pub.publish(self.msg)
        kind = estimate.status.split(':')[0]
        if kind != self.last_status:          # 'not enough data: 10 of 800' is said once
            self.last_status = kind
            self.guard.say(f'estimate: {estimate.status}')


def main(args=None):
    """Run the tone estimator (``ros2 run vts_control tone_estimator``)."""
    run_node(ToneEstimatorNode, args)


if __name__ == '__main__':
    main()
