"""
The node sets the lock-step graph tests drive: the link controller's and the faults' rigs.

:class:`Rig`: the simulator, the link controller and a bearing hold (issue 4's runs);
:class:`FaultRig`: the full node set at antiresonance tracking :data:`SINE`, with
:func:`inject` for the simulator's ``faults.*``.
"""

import math

import numpy as np
from rclpy.parameter import Parameter
from ros_harness import GraphDriver, stamp_ms
from sensor_msgs.msg import JointState
from std_msgs.msg import String

from vts_control.nodes.hold_controller import HoldController
from vts_control.nodes.link_controller import LinkControllerNode
from vts_control.nodes.stiffness_controller import StiffnessControllerNode
from vts_control.nodes.tone_estimator import ToneEstimatorNode
from vts_sim_node.node import VtsSimNode

stamp = stamp_ms


class Rig(GraphDriver):
    """Sim + link controller + bearing hold in one harness, with probes."""

    def __init__(self, harness, stiffness=70.8, plant=None, link=None):
        """Start the graph with the bearing at the stiffness's length (K_s = 15 / q_s)."""
        self.harness = harness
        bearing = 15.0 / stiffness
        self.sim = harness.add(VtsSimNode, **{'initial.bearing_position': bearing,
                                              **(plant or {})})
        self.link = harness.add(LinkControllerNode, **(link or {}))
        self.hold = harness.add(HoldController, axes=['bearing'],
                                **{'bearing.target': bearing})
        self.reference = harness.probe(JointState, '/vts/link_reference')
        self.attach(harness)

    def errors_deg(self, start, end):
        """Tracking error (reference - true link angle) in degrees between sim times."""
        truth = {stamp(m): m.position[0] for m in self.truth.messages}
        return np.degrees([m.position[0] - truth[stamp(m)] for m in self.reference.messages
                           if start * 1000 <= stamp(m) < end * 1000 and stamp(m) in truth])

    def torques(self, start, end):
        """Return the true drive torque (N*m) between sim times."""
        return np.array([m.effort[1] for m in self.truth.messages
                         if start * 1000 <= stamp(m) < end * 1000])


#: the faults' motion
SINE = {'components': [{'amplitude_deg': 5, 'frequency': 1.6}]}
FROM_REST = {'components': [{'amplitude_deg': 5, 'frequency': 1.6},
                            {'amplitude_deg': 2.5, 'frequency': 0.8}]}


class FaultRig(GraphDriver):
    """The node set at antiresonance (70.8 N*m/rad), tracking SINE from 0.05 s."""

    def __init__(self, harness):
        """Start the graph and the sine; run to 4.9 s."""
        self.harness = harness
        self.sim = harness.add(VtsSimNode, **{'initial.bearing_position': 15.0 / 70.8})
        self.link = harness.add(LinkControllerNode)
        self.estimator = harness.add(ToneEstimatorNode)
        self.stiffness = harness.add(StiffnessControllerNode, enabled=True)
        self.reference = harness.probe(JointState, '/vts/link_reference')
        self.link_status = harness.probe(String, '/vts/link_controller/status')
        self.attach(harness)
        assert self.send(SINE).startswith('accepted')
        self.until(4.9)

    def series(self, start, end):
        """Return (t, link angle, drive torque) of the ground truth in [start, end)."""
        return self.truth_series(start, end)

    def steady_peak(self):
        """Return the drive torque peak of the steady motion before the fault."""
        return float(np.max(np.abs(self.series(3.0, 4.9)[2])))

    def tracking_error_deg(self, start, end):
        """Max |reference - true link| (deg) in [start, end)."""
        truth = {stamp_ms(m): m.position[0] for m in self.truth.messages}
        return max(abs(math.degrees(m.position[0] - truth[stamp_ms(m)]))
                   for m in self.reference.messages
                   if start * 1e3 <= stamp_ms(m) < end * 1e3 and stamp_ms(m) in truth)


def inject(rig, **faults):
    """Set the simulator's ``faults.*`` parameters of ``rig``."""
    rig.sim.set_parameters([Parameter(f'faults.{k}', value=v) for k, v in faults.items()])
