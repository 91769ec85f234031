"""The simulator in real-time mode: wall-clock stepping with a zero-order hold."""

import os
import struct

from diagnostic_msgs.msg import DiagnosticArray
from sensor_msgs.msg import JointState
from vts_children import open_handles

from vts_control.nodes import cpu_latency

from vts_control.nodes.hold_controller import HoldController
from vts_sim_node.node import VtsSimNode


def test_realtime_mode_steps_on_the_wall_clock(ros):
    ros.add(VtsSimNode, mode='realtime', diagnostics_period=0.5)
    ros.add(HoldController)
    diagnostics = ros.probe(DiagnosticArray, '/diagnostics')
    states = ros.probe(JointState, '/vts/joint_states')
    assert diagnostics.wait_count(2, timeout=20.0)
    values = {kv.key: kv.value for kv in diagnostics.messages[-1].status[0].values}
    assert values['mode'] == 'realtime'
    # real time: the sim clock follows the wall clock within the counted deadline misses
    assert float(values['steps_per_wall_second']) > 200.0
    assert 'deadline_misses' in values and int(values['deadline_misses']) >= 0
    stamps = [m.header.stamp.sec + m.header.stamp.nanosec * 1e-9 for m in states.messages]
    assert all(b > a for a, b in zip(stamps, stamps[1:]))


def test_an_exception_in_a_real_time_tick_is_said_and_the_simulator_steps_on(ros):
    from std_msgs.msg import String
    sim = ros.add(VtsSimNode, mode='realtime')
    ros.add(HoldController)
    status = ros.probe(String, '/vts/vts_sim_node/status')
    states = ros.probe(JointState, '/vts/joint_states')
    assert states.wait_count(50, timeout=20.0)
    advance, failures = sim.actuator.advance, []

    def failing_once():        # a bug in the physics, once (the tick thread used to end)
        if not failures:
            failures.append(1)
            raise ZeroDivisionError('injected')
        advance()
    sim.actuator.advance = failing_once
    count = len(states.messages)
    assert status.wait_for(lambda m: any('error in the tick: ZeroDivisionError: injected'
                                         in s.data for s in m), timeout=20.0)
    assert states.wait_count(count + 200, timeout=20.0)


def test_a_simulator_asked_for_a_cpu_latency_holds_it_while_it_steps_and_lets_go_after(
        ros, tmp_path, monkeypatch):
    # as `ros2 run vts_control vts_sim_node --ros-args -p realtime.cpu_latency:=25` would;
    # a file of this test stands in for /dev/cpu_dma_latency (root only, machine-wide)
    path = tmp_path / 'cpu_dma_latency'
    path.write_bytes(b'')
    monkeypatch.setattr(cpu_latency, 'PATH', str(path))
    sim = ros.add(VtsSimNode, mode='realtime', **{'realtime.cpu_latency': 25})
    ros.add(HoldController)
    states = ros.probe(JointState, '/vts/joint_states')
    assert states.wait_count(100, timeout=20.0)
    held = open_handles(os.getpid(), path)
    ros.remove(sim)
    assert held == 1 and path.read_bytes() == struct.pack('=i', 25)
    assert open_handles(os.getpid(), path) == 0
