"""
Benchmark of issue 13 in real time: the stiffness after a frequency step, preview off and on.

``vts up --composed --rt-priority 50`` (real time, SCHED_FIFO where granted) tracks 7 deg at
the old frequency from its antiresonance with adaptation on; a multisine with the new
frequency, an explicit start 1 s ahead and the default 1 s blend follows. Judged from
``stiffness/state`` (the measured bearing position's stiffness), as
``bench/bench_tone_tracking.py`` judges the lock-step graph: when K_s stays within 2 % of
the new antiresonance (eq. (2)), against the targets (without preview two periods of the
new tone after the blend; with it 0.3 s after the start), and whether it stayed within
the span of old and new value +- 2 %. One run per step and variant.

Run: ``python bench/bench_tone_realtime.py`` (about 3 minutes; nothing else running).
"""

import json
import math
import os
import signal
import subprocess
import sys
import time

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))

from domains import bench_domain  # noqa: E402
from realtime_runs import env, NAMESPACE, ROOT, run_directory, vts  # noqa: E402, I100
from vts_control.core.natural_dynamics import antiresonance_stiffness  # noqa: E402
from vts_control.core.parameters import ModelParameters, RodParameters  # noqa: E402

STEPS = ((2.0, 1.4), (1.6, 2.0), (1.4, 2.5))
MODEL, ROD = ModelParameters(), RodParameters()


def stiffness(frequency):
    """K_s (N*m/rad) with its antiresonance at ``frequency`` Hz, eq. (2)."""
    return float(antiresonance_stiffness(2.0 * math.pi * frequency, MODEL))


def one_step(old, new, preview, domain):
    """Run one step; return (settled s after the start, within the span, announcements)."""
    from driver import Driver
    from sensor_msgs.msg import JointState
    from std_msgs.msg import String
    directory = run_directory(f'tone_{old}_{new}_{preview}')
    params = os.path.join(directory, 'params.yaml')
    with open(params, 'w', encoding='utf-8') as stream:
        stream.write(f'{NAMESPACE}/vts_sim_node:\n  ros__parameters:\n    initial:\n'
                     f'      bearing_position: {ROD.torsional_rigidity / stiffness(old)!r}\n'
                     f'{NAMESPACE}/stiffness_controller:\n  ros__parameters:\n'
                     f'    preview: {str(preview).lower()}\n')
    with open(os.path.join(directory, 'up.log'), 'w', encoding='utf-8') as log:
        up = subprocess.Popen(vts('up', '--composed', '--rt-priority', '50', '--params', params),
                              env=env(domain), cwd=ROOT, stdout=log, stderr=subprocess.STDOUT)
    driver, states, tones = None, [], []
    try:
        driver = Driver(domain)
        stamp = (lambda m: m.header.stamp.sec + m.header.stamp.nanosec * 1e-9)
        driver.node.create_subscription(JointState, f'{NAMESPACE}/stiffness/state',
                                        lambda m: states.append((stamp(m), m.position[1])), 100)
        driver.node.create_subscription(JointState, f'{NAMESPACE}/dominant_tone',
                                        lambda m: tones.append((stamp(m), m.position[9])), 100)
        driver.wait_for_graph()
        driver.send([{'amplitude_deg': 7, 'frequency': old}])
        driver.spin(1.0)
        driver.enable()
        driver.spin(6.0)
        start = driver.node.get_clock().now().nanoseconds * 1e-9 + 1.0
        driver.publisher[NAMESPACE].publish(String(data=json.dumps({
            'components': [{'amplitude_deg': 7, 'frequency': new}], 'start': start,
            'ramp': 1.0})))
        driver.spin(9.0)
    finally:
        if driver is not None:
            driver.close()
        up.send_signal(signal.SIGINT)
        up.wait(timeout=60)
    target, before = stiffness(new), stiffness(old)
    after = [(t - start, k) for t, k in states if t >= start - 1.0]
    outside = [t for t, k in after if abs(k / target - 1.0) > 0.02]
    low, high = 0.98 * min(before, target), 1.02 * max(before, target)
    announced = sum(1 for t, next_in in tones if t >= start - 1.0 and math.isfinite(next_in))
    return (outside[-1] if outside else -1.0, all(low <= k <= high for _, k in after),
            announced)


def main():
    """Run every step without and with the preview; print one line each."""
    domain = bench_domain(5, 3)
    began = time.monotonic()
    print('real time, composed, SCHED_FIFO 50; K_s within 2 % of the new antiresonance, '
          's after the new motion starts (its blend: 1 s)', flush=True)
    for old, new in STEPS:
        for preview in (False, True):
            settled, inside, announced = one_step(old, new, preview, domain)
            target = 0.3 if preview else 1.0 + 2.0 / new
            print(f'  {old} -> {new} Hz, preview {"on " if preview else "off"}: from '
                  f'{settled:.3f} s (target <= {target:.3f} s: '
                  f'{"met" if settled <= target else "MISSED"}), within old and new +- 2 %: '
                  f'{"yes" if inside else "NO"}, coming tone announced {announced} times',
                  flush=True)
    print(f'({time.monotonic() - began:.0f} s)', flush=True)


if __name__ == '__main__':
    main()
