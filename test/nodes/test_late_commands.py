"""
Commands far later than the design (lock-step's latency model at 30 ms): a fault, a calm hold.

Seen in real time on a noisy host beside a CPU hog (commands 4 ms late at the median, 22 ms
at p99): the loop left the trajectory and the supervisor faulted, as it should; the damped
hold of that day then whirled at its torque limit for 8 s. Here, deterministic: the graph
tracks 5 deg at 1.6 Hz with every command taking effect 30 ms late; the hold at 5 Hz would
keep the drive swinging (2.6 deg peak to peak offline), so it must find that out and soften.
"""

import math

import numpy as np
from ros_harness import GraphDriver
from std_msgs.msg import String

from vts_control.nodes.link_controller import LinkControllerNode
from vts_control.nodes.stiffness_controller import StiffnessControllerNode
from vts_sim_node.node import VtsSimNode

SINE = {'components': [{'amplitude_deg': 5, 'frequency': 1.6}]}


def test_commands_30_ms_late_end_in_a_fault_and_a_hold_that_softens_and_calms(ros):
    ros.add(VtsSimNode, **{'initial.bearing_position': 15.0 / 70.8,
                           'lockstep.command_delay': 0.03})
    link = ros.add(LinkControllerNode)
    ros.add(StiffnessControllerNode)                 # adaptation off: holds the bearing
    status = ros.probe(String, '/vts/link_controller/status')
    driver = GraphDriver()
    driver.attach(ros)
    assert driver.send(SINE).startswith('accepted')
    driver.until(12.0)
    assert link.supervisor.mode == 'fault', link.supervisor.reason
    t, angle, drive, torque = driver.truth_series(names=('link', 'drive', 'torque'))
    # the commands in flight still take effect (30 ms), then the current loop's lag
    after = t > link.supervisor.fault_time + 0.035
    assert np.max(np.abs(angle)) <= math.radians(65.0)
    assert np.max(np.abs(torque[after])) <= link.controller.gains.fault_torque_limit + 1e-9
    last = t > 11.0
    assert np.ptp(angle[last]) < math.radians(2.5) and np.ptp(drive[last]) < math.radians(0.5), (
        math.degrees(np.ptp(angle[last])), math.degrees(np.ptp(drive[last])))
    said = [m.data for m in status.messages]
    assert sum('softened to 2.5 Hz' in line for line in said) == 1, said
