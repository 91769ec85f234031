"""
Lost and late states in lock-step (issue 10): what real time does to the loop, repeatably.

The simulator's fault injection drops states in bursts (5 of every 100), at random (13 %),
and makes commands take effect a period late (5 of every 100, and every other one). Judged
against the same graph undisturbed over the same span: the energy per oscillation moves by
less than 20 %, the drive torque never rises above the undisturbed peak by more than 2 % (the
peak of the steady motion itself varies by about 1 % from period to period: the drive sticks
and slips; measured: lost bursts -0.1 %, late commands +1.1 to +1.8 %), and
with 13 % of the states lost the dominant tone stays within 0.5 % of the command.
"""

import numpy as np
import pytest
from rigs import FaultRig, inject
from ros_harness import RosHarness, stamp_ms
from sensor_msgs.msg import JointState

START, END = 6.0, 11.625                    # nine periods of 1.6 Hz


def measure(harness, **faults):
    """Run the fault rig with ``faults`` from 4.9 s; return (peak torque, energy, tones)."""
    rig = FaultRig(harness)
    tone = harness.probe(JointState, '/vts/dominant_tone')
    if faults:
        inject(rig, **faults)
    rig.until(END)
    _, _, torque = rig.series(START, END)
    power = [m.position[5] for m in rig.truth.messages if START * 1e3 <= stamp_ms(m) < END * 1e3]
    energy = float(np.sum(np.abs(power)) * 1e-3 / 9.0)
    frequencies = np.array([dict(zip(m.name, m.position))['frequency']
                            for m in tone.messages if stamp_ms(m) >= START * 1e3])
    return float(np.max(np.abs(torque))), energy, frequencies


@pytest.fixture(scope='module')
def undisturbed():
    with RosHarness() as harness:
        yield measure(harness)


@pytest.mark.parametrize('faults', [{'drop_burst': [5, 100]}, {'late_burst': [5, 100]},
                                    {'late_burst': [1, 2]}, {'drop_probability': 0.13}],
                         ids=['5-of-100-lost', '5-of-100-late', 'every-other-late',
                              '13-percent-lost'])
def test_lost_or_late_states_leave_the_energy_and_the_torque_alone(ros, undisturbed, faults):
    peak, energy, frequencies = measure(ros, **faults)
    base_peak, base_energy, _ = undisturbed
    assert abs(energy / base_energy - 1.0) <= 0.20, (energy, base_energy)
    assert peak <= 1.02 * base_peak, (peak, base_peak)
    assert frequencies.size > 50
    assert np.max(np.abs(frequencies / 1.6 - 1.0)) <= 0.005
