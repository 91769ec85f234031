"""
Benchmark of restarts and gaps (issue 11): the torque of getting back onto the trajectory.

Closed loop without ROS (:mod:`closed_loop`, the node's control law and reference
generator). Events, each at ``PHASES`` points of the motion's period:

- *restart*: the link controller's process dies; its last command holds for 4 periods
  (a lock-step restart), then a new process starts from the measured motion with the
  command handed over (``vts up``'s ``resume_file``: there at the first state);
- *gap 20 / 50 / 60 / 100 ms*: no states (a stall); the held command runs on, then the
  controller re-enters;
- *bursts*: 6 gaps of 5-28 ms in 0.3 s, as a real-time run without SCHED_FIFO lost states to
  its link controller (from a bag of ``bench_realtime.py``).

Each is run four times in the same process: as now; without the span (beyond the bridge
the re-entry starts from the encoders' velocities, not from velocities spanned across the
gap, :mod:`vts_control.core.gap_span`); with no bridging either (``gains.bridge_limit``
0.1 ms: every gap beyond ``gap_limit`` drops the observer's disturbances and the tones'
corrections); and also without the rejoin of a restart (a restarted controller given its
trajectory back while the link is still on it rejoins it,
:func:`vts_control.core.entry_pieces.rejoin`; without, it blends back). A gap's re-entry
settles the measured state's offset from the trajectory
(:mod:`vts_control.core.entry_correction`) in every variant. Printed: the worst and the
median peak drive torque after the event over the steady peak, and the link's largest
distance from its commanded trajectory (deg; the re-entry's own reference may leave it).
Bound (issue 11): the steady peak + 20 %. ``--events gap`` runs only the events whose name
starts so. The drive's watchdog zeroes its current 50 ms into a gap, as the simulator's
does; ``--driver-holds``: a driver that holds the last command however long the gap.
"""

import argparse
from dataclasses import replace
import math
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))

from closed_loop import (  # noqa: E402
    burst_gaps, BURSTS, controller_for, reference_for, run, Scenario)
import numpy as np  # noqa: E402
from vts_control.core.gains import LinkControlGains  # noqa: E402
from vts_control.core.gap_span import SPAN_LIMIT  # noqa: E402
from vts_control.core.reference import positions  # noqa: E402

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
EVENTS = {'restart': None, 'gap 20 ms': 20, 'gap 50 ms': 50, 'gap 60 ms': 60,
          'gap 100 ms': 100, 'bursts': BURSTS}
BRIDGE = LinkControlGains().bridge_limit
#: the variants compared: (label, rejoin, bridge_limit s, span limit s)
VARIANTS = (('no rejoin, no bridge', False, 1e-4, 0.0), ('rejoin, no bridge', True, 1e-4, 0.0),
            ('no span', True, BRIDGE, 0.0), ('now', True, BRIDGE, SPAN_LIMIT))


def scenario(tones, event, at, rejoin, watchdog):
    """Return the Scenario of one event at ``at`` s (``watchdog``: s, None: the drive holds)."""
    missed = EVENTS[event]
    common = {'tones': tones, 'seconds': at + 3.0, 'settle': 4.5, 'rejoin': rejoin,
              'watchdog': watchdog}
    if missed is None:
        return Scenario(restart=(at, 0.0), gaps=((round(at - HELD * 1e-3, 3), HELD),), **common)
    gaps = burst_gaps(at) if missed is BURSTS else ((at, missed),)
    return Scenario(gaps=gaps, **common)


def outcome(tones, event, rejoin, bridge, span, steady, watchdog):
    """Return (worst, median) peak torque over ``steady``, the largest distance off (deg)."""
    period = 1.0 / min(f for _, f in tones)
    peaks, error = [], 0.0
    for at in START + np.arange(PHASES) * period / PHASES:
        at = round(float(at), 3)
        controller = controller_for(replace(LinkControlGains(), bridge_limit=bridge))
        controller.span_limit = span
        case = scenario(tones, event, at, rejoin, watchdog)
        result = run(case, controller)
        t = np.array(result.series['t'])
        after = t >= at - HELD * 1e-3
        torque = np.abs(np.array(result.series['torque']))[after]
        commanded = positions(reference_for(case, piece=True), t)
        deviation = np.array(result.series['link']) - commanded
        peaks.append(torque.max() / steady)
        error = max(error, float(np.degrees(np.abs(deviation[after]).max())))
    return max(peaks), float(np.median(peaks)), error


def main(argv=None):
    """Print the table: each motion and event (``--events PREFIX``), in each variant."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[1])
    parser.add_argument('--events', default='', help='only the events starting so (gap, ...)')
    parser.add_argument('--variant', default='', help='only this variant (now, ...)')
    parser.add_argument('--driver-holds', action='store_true',
                        help='the drive holds the last command through a gap (no watchdog)')
    args = parser.parse_args(argv)
    watchdog = None if args.driver_holds else Scenario().watchdog
    chosen = [e for e in EVENTS if e.startswith(args.events)]
    variants = [v for v in VARIANTS if v[0] == args.variant] if args.variant else VARIANTS
    print(f'restarts and gaps, {PHASES} phases each; peak torque after the event / steady '
          f'peak (worst, median), the largest distance of the link off its commanded trajectory; '
          + ('the driver holds the last command' if watchdog is None else
             f'the driver zeroes the drive {1e3 * watchdog:g} ms into a gap'))
    print(f'{"motion":<40} {"event":<10} ' + ' '.join(f'{v[0]:>24}' for v in variants))
    for name, tones in MOTIONS.items():
        steady = run(Scenario(tones=tones, seconds=7.0, settle=4.5),
                     controller_for(LinkControlGains())).peak_torque
        for event in chosen:
            cells = []
            for _, rejoin, bridge, span in variants:
                worst, median, error = outcome(tones, event, rejoin, bridge, span, steady,
                                               watchdog)
                cells.append(f'{worst:5.2f}x {median:5.2f}x {error:8.3f} deg')
            print(f'{name:<40} {event:<10} ' + ' '.join(f'{c:>24}' for c in cells), flush=True)
    print('bound (issue 11): 1.20x; the span acts on gaps beyond gains.bridge_limit up to '
          f'{SPAN_LIMIT:g} s; the rows "no span" and "now" differ only there')


if __name__ == '__main__':
    main()
