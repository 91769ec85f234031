"""
``tone_estimator``: the dominant tone of the desired link trajectory, from stamped samples.

Subscribes ``link_reference`` (q_l,d in ``position[0]``, at any rate: the samples are
resampled on their stamps, so a lost one never biases the frequency) and feeds a tracker of
:mod:`vts_control.core.tone_trackers` (``method``: ``multires`` by default, ``window`` the
first release's). Every ``update_period`` s of stamps it publishes ``dominant_tone``
(sensor_msgs/JointState, values in ``position``: ``frequency`` Hz, ``amplitude`` rad,
``phase`` rad, ``power_share``, ``confidence``, ``valid`` 0/1, ``frequency_sigma`` Hz, and
inside a command's blend the coming tone: ``next_frequency`` Hz, ``next_amplitude`` rad,
``next_in`` s after the stamp; NaN when there is none) and, once per change of status, a line
on ``~/status``. The tracker settings are live (the tracker is rebuilt with the samples it
holds).
"""

import math
import time

from rclpy.node import Node
from rclpy.qos import QoSProfile
from sensor_msgs.msg import JointState
from vts_control.core.tone_message import TONE_FIELDS
from vts_control.core.tone_trackers import make_tracker, METHODS
from vts_control.core.tone_tracking import TRACKER_SPEC, TrackerSettings
from vts_control.nodes import topics
from vts_control.nodes.guard import CallbackGuard
from vts_control.nodes.messages import stamp_from_ns, subscribe_joint_states
from vts_control.nodes.ros_params import declare, LiveParameters
from vts_control.nodes.runner import run_node

SILENCE_S = 0.5        # after this long without samples, older stamps start afresh


class ToneEstimatorNode(Node):
    """Thin wrapper around a stamped tone tracker."""

    def __init__(self, **kwargs):
        """Declare the method and the live tracker settings; subscribe to the reference."""
        super().__init__('tone_estimator', **kwargs)
        self.guard = CallbackGuard(self)
        self.method = declare(self, 'method', 'multires', f'tracker: one of {", ".join(METHODS)}')
        if self.method not in METHODS:
            raise ValueError(f'parameter method = {self.method!r}: must be one of '
                             f'{", ".join(METHODS)}')
        self.live = LiveParameters(self)
        settings = self.live.group('tracker', TrackerSettings, TRACKER_SPEC,
                                   self._set_settings)
        self.tracker = make_tracker(self.method, settings)
        # the tracker runs on seconds since its first sample: a real-time stamp (1.8e9 s)
        # as a float is 0.24 us coarse, and the blend fit, exact to 1e-10 of the amplitude
        # on lock-step's times, lost the announcement of a coming tone on those
        self.last_stamp = self.last_wall = self.origin_ns = None
        self.tone_pub = self.create_publisher(JointState, topics.DOMINANT_TONE, 10)
        self.msg = JointState(name=list(TONE_FIELDS))
        subscribe_joint_states(self, topics.LINK_REFERENCE, self.on_reference,
                               QoSProfile(depth=100))

    def _set_settings(self, settings):
        """Rebuild the tracker with new settings, keeping the samples it holds."""
        old = self.tracker.resampler
        self.tracker = make_tracker(self.method, settings)
        if old.size:
            for t, q in zip(*old.window(old.size)):
                self.tracker.push(float(t), float(q))
        self.guard.say(f'tracker settings changed; {old.size} samples kept')

    def on_reference(self, msg):
        """Check and take one sample; publish an estimate when one is due."""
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
            self.tracker = make_tracker(self.method, self.tracker.settings)   # restarted
            self.origin_ns = None
        if self.origin_ns is None:
            self.origin_ns = msg.stamp_ns
        self.last_stamp, self.last_wall = msg.stamp_ns, wall
        estimate = self.tracker.step((msg.stamp_ns - self.origin_ns) * 1e-9, msg.position[0])
        if estimate is not None:
            self.publish(estimate, msg.stamp_ns)

    def publish(self, estimate, stamp_ns):
        """Publish one estimate on ``dominant_tone``; say a new status once."""
        tone, nan = estimate.tone, math.nan
        following = estimate.next_tone
        self.msg.header.stamp = stamp_from_ns(stamp_ns)
        self.msg.position = ([tone.frequency, tone.amplitude, tone.phase, tone.power_share,
                              estimate.confidence, 1.0] if tone is not None
                             else [nan, nan, nan, 0.0, 0.0, 0.0]) + [
            estimate.frequency_sigma,
            following.frequency if following else nan,
            following.amplitude if following else nan,
            # a takeover the tracker still announces at its moment is due now, not past (the
            # stiffness controller refuses a negative next_in; lock-step then waits for it)
            max(estimate.next_time - (stamp_ns - (self.origin_ns or 0)) * 1e-9, 0.0)
            if following else nan]
        self.tone_pub.publish(self.msg)
        if estimate.changed:
            self.guard.say(f'estimate: {estimate.status}')


def main(args=None):
    """Run the tone estimator (``ros2 run vts_control tone_estimator``)."""
    run_node(ToneEstimatorNode, args)


if __name__ == '__main__':
    main()
