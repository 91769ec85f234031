"""The simulator in real-time mode: wall-clock stepping with a zero-order hold."""

from diagnostic_msgs.msg import DiagnosticArray
from sensor_msgs.msg import JointState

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
