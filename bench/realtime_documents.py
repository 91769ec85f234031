"""
Big documents while tracking (bench_realtime): a 10,000-point trajectory and a 1 MB document.

Sent together 5 times to ``vts up`` in real time with SCHED_FIFO, composed and in processes;
printed per send: the time the commands kept the link controller's 1 kHz thread, its answer
time and the command latency (maxima per second, beside the quiet seconds before each send),
the UDP datagrams dropped at a full receive buffer meanwhile, and, for the same seconds, the
longest wake-up lateness of a 1 kHz SCHED_FIFO loop in a process of its own (the host's
floor, :mod:`host_probe`). The parse runs off the 1 kHz path; ``intake_costs.py`` measures
each of its steps alone. Every process started here is ended by its PID.
"""

import json
import math
import signal
import subprocess
import time

from host_probe import HostProbe
import numpy as np
from realtime_runs import env, NAMESPACE, vts
from realtime_soak import LINK, maxima, SIM


def big_trajectory(points=10000):
    """Return a JointTrajectory of ``points`` samples of 5 deg at 1.6 Hz, 10 ms apart."""
    from trajectory_msgs.msg import JointTrajectory, JointTrajectoryPoint
    trajectory = JointTrajectory(joint_names=['link'])
    for k in range(points):
        t = 0.01 * k
        trajectory.points.append(JointTrajectoryPoint(
            positions=[math.radians(5) * math.sin(2 * math.pi * 1.6 * t)]))
        trajectory.points[-1].time_from_start.sec = int(t)
        trajectory.points[-1].time_from_start.nanosec = int(round((t % 1) * 1e9))
    return trajectory


def window_maxima(driver, seconds):
    """Spin ``seconds``; return the diagnostics received meanwhile, as (name, values)."""
    mark = len(driver.history)
    driver.spin(seconds)
    return driver.history[mark:]


def udp_receive_drops():
    """Return the machine's count of UDP datagrams dropped at a full receive buffer."""
    with open('/proc/net/snmp') as f:
        rows = [line.split() for line in f if line.startswith('Udp:')]
    return int(rows[1][rows[0].index('RcvbufErrors')])


def _ms(value):
    """Format a probe's lateness (ms); it keeps only wake-ups later than 0.2 ms."""
    return f'{value:.2f}' if value else '<0.2'


def big_documents(domain, repeats=5, modes=(False, True)):
    """
    Send a 10,000-point trajectory and a 1 MB document while tracking; print the latencies.

    Each send's seconds (until both answers, and the diagnostics second after) are set
    beside the 3 quiet seconds just before it: the maximum of the command latency per second
    in each, per send, and the median over the sends (this machine's quiet seconds alone
    reach several milliseconds now and then). The UDP datagrams the kernel dropped at a full
    receive buffer meanwhile (machine-wide) are counted too, and a probe process beside the
    graph gives the host's own floor in the same seconds (:mod:`host_probe`).
    """
    from driver import Driver
    from std_msgs.msg import String
    from trajectory_msgs.msg import JointTrajectory
    trajectory, document = big_trajectory(), json.dumps({'x': 'y' * (1 << 20)})
    for processes in modes:
        up = subprocess.Popen(vts('up', '--processes' if processes else '--composed',
                                  '--rt-priority', '50'), env=env(domain),
                              stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
        driver = Driver(domain)
        lines = driver.answers[NAMESPACE]
        pairs, answers, drops, windows = [], [], 0, []
        probe = None
        try:
            driver.wait_for_graph()
            driver.send([{'amplitude_deg': 5, 'frequency': 1.6}])
            publisher = driver.node.create_publisher(JointTrajectory,
                                                     f'{NAMESPACE}/trajectory', 10)
            driver.wait(lambda: publisher.get_subscription_count() > 0, 10.0, 'no listener')
            driver.spin(3.0)
            probe = HostProbe()
            for _ in range(repeats):
                began = time.time()
                quiet = window_maxima(driver, 3.0)
                mark, count, dropped = len(driver.history), len(lines), \
                    udp_receive_drops()
                sent = time.time()
                publisher.publish(trajectory)
                driver.publisher[NAMESPACE].publish(String(data=document))
                driver.wait(lambda: len(lines) >= count + 2, 60.0, 'no answers')
                driver.spin(2.2)        # the diagnostics second of the answers is complete
                drops += udp_receive_drops() - dropped
                pairs.append((quiet, driver.history[mark:]))
                windows.append((began, sent, time.time()))
                answers = lines[count:count + 2]
        finally:
            if probe is not None:
                probe.stop()
            driver.close()
            up.send_signal(signal.SIGINT)
            up.wait(timeout=60)
        print(f'  {"processes" if processes else "composed"}: answers '
              f'{[a[:48] for a in answers]}', flush=True)
        for label, name, key in (('time the commands kept the 1 kHz thread', LINK,
                                  'command_intake_max_ms'),
                                 ('link controller answer time', LINK, 'compute_max_ms'),
                                 ('command latency', SIM, 'command_latency_window_max_ms')):
            busy = [max(maxima(b, name, key), default=math.nan) for _, b in pairs]
            quiet = [max(maxima(q, name, key), default=math.nan) for q, _ in pairs]
            print(f'    {label}, max per second, per send: with the sends '
                  f'{" ".join(f"{x:.2f}" for x in busy)} ms (median {np.median(busy):.3f}), '
                  f'in the 3 quiet seconds before {" ".join(f"{x:.2f}" for x in quiet)} ms '
                  f'(median {np.median(quiet):.3f})', flush=True)
        floor = [(probe.longest(s, e), probe.longest(b, s)) for b, s, e in windows]
        print("    the host's floor (a 1 kHz SCHED_FIFO 60 loop in a process of its own, its "
              'longest wake-up lateness), per send: with the sends '
              f'{" ".join(_ms(busy) for busy, _ in floor)} ms, in the quiet seconds before '
              f'{" ".join(_ms(quiet) for _, quiet in floor)} ms', flush=True)
        print(f'    UDP datagrams dropped at a full receive buffer during the sends: {drops}',
              flush=True)
        print('    (target: the sends delay no command by more than 1 ms)', flush=True)
