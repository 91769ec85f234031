"""``vts calibrate``'s experiment against the simulated actuator recovers eq. (11)."""

import pytest
from std_msgs.msg import String

from vts_control.core.calibration import load_calibration, save_calibration
from vts_control.nodes.calibrator import CalibratorNode
from vts_sim_node.node import VtsSimNode


def test_calibration_recovers_the_rod_map_within_one_percent(ros, tmp_path):
    ros.add(VtsSimNode)
    calibrator = ros.add(CalibratorNode, positions=4)
    status = ros.probe(String, '/vts/calibrator/status')
    assert status.wait_for(lambda m: any(s.data.startswith('done') for s in m), timeout=180.0)
    table, frequencies = calibrator.result
    assert table.torsional_rigidity == pytest.approx(15.0, rel=0.01)
    for length, stiffness in zip(table.lengths, table.stiffnesses):
        assert stiffness == pytest.approx(15.0 / length, rel=0.01)
    path = tmp_path / 'calibration.yaml'
    save_calibration(table, frequencies, path)
    loaded = load_calibration(path)
    assert loaded.length_for(75.0) == pytest.approx(0.2, rel=0.01)


def test_a_calibration_that_measures_no_oscillation_says_so_and_holds(ros):
    # no deflection, no free oscillation: the measurement fails at the first position; it
    # used to raise at every state after it, answer none, and leave vts calibrate waiting
    from sensor_msgs.msg import JointState
    sim = ros.add(VtsSimNode)
    calibrator = ros.add(CalibratorNode, positions=3, deflection_deg=0.0)
    status = ros.probe(String, '/vts/calibrator/status')
    assert status.wait_for(lambda m: any(s.data.startswith('calibration failed at q_s =')
                                         and 'zero crossings' in s.data for s in m),
                           timeout=120.0), [s.data for s in status.messages]
    assert calibrator.done and calibrator.result is None and 'holding' in calibrator.failure
    commands = ros.probe(JointState, '/vts/drive/command')
    step = sim.actuator.step
    assert commands.wait_count(200, timeout=30.0) and sim.actuator.step >= step + 200
    assert calibrator.guard.errors == 0
