"""The live line of ``vts up`` (:mod:`vts_control.bringup.health`), from real diagnostics."""

import itertools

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


def test_a_diagnostics_message_that_does_not_decode_is_ignored_and_said_once(ros):
    ros.add(VtsSimNode, mode='realtime', diagnostics_period=0.2)
    ros.add(HoldController)
    lines = []
    monitor = HealthMonitor(ros.probe_node, ['/vts'], log=lines.append, every=0)
    rogue = ros.probe_node.create_publisher(DiagnosticArray, '/diagnostics', 10)
    garbage = itertools.cycle((b'\x00\x01\x00\x00\x01', b'\xff' * 7,
                               b'\x00\x01\x00\x00' + b'\x01' * 40))

    def send():   # no typed probe on the topic (rclpy could not take these): check here
        rogue.publish(next(garbage))
        ros.check_waits()
    ros.probe_node.create_timer(0.05, send)
    assert ros.wait_until(lambda: monitor.refused >= 3
                          and 'states_per_second' in monitor.latest.get('/vts', {}), 20.0)
    assert len(lines) == 1 and 'does not decode' in lines[0], lines
    assert ' states/s, on time ' in monitor.describe('/vts')
