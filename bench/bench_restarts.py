"""
Benchmark of restarts and gaps (issue 11): the torque of getting back onto the trajectory.

Closed loop without ROS (:mod:`closed_loop`, the node's control law and reference
generator). Events, each at ``PHASES`` points of the motion's period:

- *restart*: the link controller's process dies; its last command holds for 4 periods
  (a lock-step restart), then a new process starts from the measured motion with the
  command handed over (``vts up``'s ``resume_file``: there at the first state);
- *gap 20 / 60 ms*: no states (a stall); the held command runs on, then the controller
  re-enters;
- *bursts*: 6 gaps of 5-28 ms in 0.3 s, as a real-time run without SCHED_FIFO lost states to
  its link controller (from a bag of ``bench_realtime.py``).

Each is run three times in the same process: as now; with no bridging (``gains.bridge_limit``
0.1 ms: every gap beyond ``gap_limit`` drops the observer's disturbances and the tones'
corrections, and the reference re-enters from the encoders' velocities, the behaviour
before the bridge); and also without the rejoin (a link still on its trajectory rejoins it,
:func:`vts_control.core.entry_pieces.rejoin`; without, the start continues one fitted tone
and blends back: the behaviour before the rejoin). Printed: the
worst and the median peak drive torque after the event over the steady peak, and the
largest tracking error (deg). Bound for restarts (issue 11): the steady peak + 20 %.
"""

from dataclasses import replace
import math
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))

from closed_loop import burst_gaps, BURSTS, controller_for, run, Scenario  # noqa: E402
import numpy as np  # noqa: E402
from vts_control.core.gains import LinkControlGains  # noqa: E402

PHASES = 12
START = 5.0                      # s: the first event (the tones have settled by 4.5 s)
MOTIONS = {
    '5 deg 1.6 Hz': ((math.radians(5.0), 1.6),),
    'Figure 7: 10 deg 1.6 Hz + 5 deg 0.8 Hz': ((math.radians(10.0), 1.6),
                                               (math.radians(5.0), 0.8)),
    'dual sine: 5 deg 1.6 Hz + 5 deg 2.4 Hz': ((math.radians(5.0), 1.6),
                                               (math.radians(5.0), 2.4)),
}
HELD = 4                         # periods the lost process's last command holds
EVENTS = {'restart': None, 'gap 20 ms': 20, 'gap 60 ms': 60, 'bursts': BURSTS}
#: the variants compared: (label, rejoin, bridge_limit s)
VARIANTS = (('no rejoin, no bridge', False, 1e-4), ('rejoin, no bridge', True, 1e-4),
            ('now', True, LinkControlGains().bridge_limit))


def scenario(tones, event, at, rejoin):
    """Return the Scenario of one event at ``at`` s."""
    missed = EVENTS[event]
    if missed is None:
        return Scenario(tones=tones, seconds=at + 3.0, settle=4.5, restart=(at, 0.0),
                        gaps=((round(at - HELD * 1e-3, 3), HELD),), rejoin=rejoin)
    gaps = burst_gaps(at) if missed is BURSTS else ((at, missed),)
    return Scenario(tones=tones, seconds=at + 3.0, settle=4.5, gaps=gaps, rejoin=rejoin)


def outcome(tones, event, rejoin, bridge, steady):
    """Return (worst, median) peak torque over ``steady`` and the largest error (deg)."""
    period = 1.0 / min(f for _, f in tones)
    peaks, error = [], 0.0
    for at in START + np.arange(PHASES) * period / PHASES:
        at = round(float(at), 3)
        result = run(scenario(tones, event, at, rejoin),
                     controller_for(replace(LinkControlGains(), bridge_limit=bridge)))
        t = np.array(result.series['t'])
        after = t >= at - HELD * 1e-3
        torque = np.abs(np.array(result.series['torque']))[after]
        deviation = np.array(result.series['link']) - np.array(result.series['reference'])
        peaks.append(torque.max() / steady)
        error = max(error, float(np.degrees(np.abs(deviation[after]).max())))
    return max(peaks), float(np.median(peaks)), error


def main():
    """Print the table: each motion and event, in each variant."""
    print(f'restarts and gaps, {PHASES} phases each; peak torque after the event / steady '
          f'peak (worst, median), largest tracking error')
    print(f'{"motion":<40} {"event":<10} ' + ' '.join(f'{v[0]:>24}' for v in VARIANTS))
    for name, tones in MOTIONS.items():
        steady = run(Scenario(tones=tones, seconds=7.0, settle=4.5),
                     controller_for(LinkControlGains())).peak_torque
        for event in EVENTS:
            cells = []
            for _, rejoin, bridge in VARIANTS:
                worst, median, error = outcome(tones, event, rejoin, bridge, steady)
                cells.append(f'{worst:5.2f}x {median:5.2f}x {error:8.3f} deg')
            print(f'{name:<40} {event:<10} ' + ' '.join(f'{c:>24}' for c in cells), flush=True)
    print('bound for restarts (issue 11): 1.20x; after a gap one tone rejoins only where the '
          'jerk matches too (REJOIN_JERK), so its rows change little')


if __name__ == '__main__':
    main()
