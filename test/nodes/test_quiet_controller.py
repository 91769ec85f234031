"""
The quiet link controller in the graph (issue 12's headline), lock-step, judged from the topics.

Figure 9's motion (5 deg at 1.6 Hz) at antiresonance (K_s 70.8 N*m/rad, the bearing held):
per oscillation from ``ground_truth`` the mechanical energy (|tau q_a'| at the physics step)
and the electrical (|U I| of the drive, at the 1 ms samples); the drive command's part that
is not the motion (``drive/command`` after a fit of 5 harmonics of 1.6 Hz); the tracking of
the true link against ``link_reference``. The first controller beside it (the classic law
with its own gains, :data:`~vts_control.core.gains.CLASSIC_GAINS`), in the same graph, shows
what the bounds separate.
"""

from dataclasses import fields

import numpy as np
import pytest
from rigs import Rig
from ros_harness import stamp_ms
from sensor_msgs.msg import JointState

from vts_control.analysis.harmonics import harmonic_residual
from vts_control.core.gains import CLASSIC_GAINS, LinkControlGains

FREQUENCY, START, END = 1.6, 5.0, 8.75           # Hz; s of sim time: 6 whole periods
FIGURE_9 = {'components': [{'amplitude_deg': 5, 'frequency': FREQUENCY}], 'ramp': 1.0}
LAWS = {'observer': {}, 'classic': {
    f'gains.{f.name}': getattr(CLASSIC_GAINS, f.name) for f in fields(CLASSIC_GAINS)
    if getattr(CLASSIC_GAINS, f.name) != getattr(LinkControlGains(), f.name)}}


def figures(law, ros):
    """Run Figure 9 with the link controller's law (:data:`LAWS`); return its four figures."""
    rig = Rig(ros, link=LAWS[law])
    commands = ros.probe(JointState, '/vts/drive/command')
    assert rig.send(FIGURE_9).startswith('accepted')
    rig.until(END)
    truth = [m for m in rig.truth.messages if START * 1e3 <= stamp_ms(m) < END * 1e3]
    oscillations = (END - START) * FREQUENCY
    mechanical = sum(m.velocity[5] for m in truth) * 1e-3 / oscillations
    electrical = sum(abs(m.effort[3]) for m in truth) * 1e-3 / oscillations
    drive = [(stamp_ms(m) / 1e3, m.effort[0]) for m in commands.messages
             if START * 1e3 <= stamp_ms(m) < END * 1e3]
    t, torque = (np.array(column) for column in zip(*drive))
    residual = float(np.sqrt(np.mean(harmonic_residual(t, torque, FREQUENCY) ** 2)))
    tracking = float(np.sqrt(np.mean(rig.errors_deg(START, END) ** 2)))
    print(f'{law}: mechanical {mechanical:.4f} J, electrical {electrical:.3f} J per '
          f'oscillation, torque residual {residual:.2f} N*m rms, tracking {tracking:.4f} deg')
    return mechanical, electrical, residual, tracking


@pytest.mark.parametrize('law', list(LAWS))
def test_figure_9_at_antiresonance_is_quiet_and_cheap(ros, law):
    mechanical, electrical, residual, tracking = figures(law, ros)
    quiet = mechanical <= 0.020 and electrical <= 0.45 and residual <= 0.5 and tracking <= 0.01
    assert quiet == (law == 'observer'), (mechanical, electrical, residual, tracking)
