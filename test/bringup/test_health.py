"""The live line of ``vts up`` (:mod:`vts_control.bringup.health`), from real diagnostics."""

from diagnostic_msgs.msg import DiagnosticArray

from vts_control.bringup.health import HealthMonitor
from vts_control.nodes.hold_controller import HoldController
from vts_sim_node.node import VtsSimNode


def test_a_real_time_simulator_not_started_yet_is_not_called_lock_step(ros):
    ros.add(VtsSimNode, mode='realtime', autostart=False, diagnostics_period=0.2)
    diagnostics = ros.probe(DiagnosticArray, '/diagnostics')
    monitor = HealthMonitor(ros.probe_node, ['/vts'], log=None, every=0)
    assert diagnostics.wait_for(lambda m: '/vts' in monitor.latest, timeout=20.0)
    assert monitor.describe('/vts') == '/vts: real time, no periods yet (waiting for the start)'


def test_a_running_real_time_simulator_gives_its_rate_and_deadlines(ros):
    ros.add(VtsSimNode, mode='realtime', diagnostics_period=0.2)
    ros.add(HoldController)
    diagnostics = ros.probe(DiagnosticArray, '/diagnostics')
    monitor = HealthMonitor(ros.probe_node, ['/vts'], log=None, every=0)
    assert diagnostics.wait_for(lambda m: 'states_per_second' in monitor.latest.get('/vts', {}),
                                timeout=20.0)
    line = monitor.describe('/vts')
    assert ' states/s, on time ' in line and 'command latency p50 ' in line, line
