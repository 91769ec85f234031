"""What the benchmarks measure live, from the simulator's ground truth (raw, decoded here)."""

import math

from rclpy.qos import QoSProfile
from sensor_msgs.msg import JointState
from vts_control.nodes.cdr import JointStateDecoder

QOS = QoSProfile(depth=1000)


class TruthMeter:
    """Integrate the true |tau qdot_a| of the drive; keep torque, link and tracking peaks."""

    def __init__(self, node, namespace='/vts'):
        """Subscribe ``node`` to the ground truth and the reference of ``namespace``."""
        self.truth_decoder, self.reference_decoder = JointStateDecoder(), JointStateDecoder()
        node.create_subscription(JointState, f'{namespace}/ground_truth', self._on_truth, QOS,
                                 raw=True)
        node.create_subscription(JointState, f'{namespace}/link_reference', self._on_reference,
                                 QOS, raw=True)
        self.links, self.references = {}, {}
        self.reset()

    def reset(self):
        """Start the integral and the peaks afresh."""
        self.energy, self.start, self.end, self.last = 0.0, None, None, None
        self.torque = self.link = 0.0
        self.links.clear()
        self.references.clear()

    def _on_truth(self, data):
        msg = self.truth_decoder.decode(data)
        t = msg.stamp_ns * 1e-9
        if self.last is not None:
            self.energy += msg.velocity[5] * (t - self.last)      # mean |tau qdot_a| (W)
        self.start = t if self.start is None else self.start
        self.last = self.end = t
        self.torque = max(self.torque, abs(msg.effort[1]))
        self.link = max(self.link, abs(msg.position[0]))
        self.links[msg.stamp_ns // 1000] = msg.position[0]

    def _on_reference(self, data):
        msg = self.reference_decoder.decode(data)
        self.references[msg.stamp_ns // 1000] = msg.position[0]

    def energy_per_oscillation(self, period):
        """Return the mean true mechanical energy per ``period`` s since the reset (J)."""
        span = (self.end - self.start) if self.start is not None else 0.0
        return self.energy * period / span if span > 0 else math.nan

    def peak_torque(self):
        """Return the largest |drive torque| since the reset (N*m)."""
        return self.torque

    def peak_link(self):
        """Return the largest |link angle| since the reset (rad)."""
        return self.link

    def last_error(self, seconds=1.0):
        """Return the largest |reference - truth| at shared stamps in the last ``seconds``."""
        if not self.references:
            return math.nan
        newest = max(self.references)
        errors = [abs(q - self.links[k]) for k, q in self.references.items()
                  if k in self.links and k >= newest - seconds * 1e6]
        return max(errors) if errors else math.nan
