"""
The long real-time runs of bench_realtime: the soak, big documents, a stalled controller.

- soak: ``vts up --processes`` in real time with ``vts record`` for MINUTES, 5 deg at 1.6 Hz
  with adaptation on: watchdog trips and faults (none allowed), the memory (RSS) of every
  process after the first minute and at the end (growth <= 10 %), the bag gapless, and
  ``vts energy`` on it against the live figure this process integrated from the ground truth;
- documents: while tracking, a 10,000-point trajectory and a 1 MB document are sent; the
  command latency around them (the parse runs off the 1 kHz path);
- stall: the link controller is stopped (SIGSTOP) for 0.5 s and continued: peak torque, link
  excursion, and whether the sine is tracked again.
Every process started here is ended by its PID.
"""

import json
import math
import os
import signal
import subprocess
import sys
import tempfile
import time

import numpy as np
from realtime_runs import env, host_steal_ms, vts

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


def rss_kb(pid):
    """Return the resident memory of ``pid`` in kB."""
    with open(f'/proc/{pid}/status', encoding='utf-8') as stream:
        for line in stream:
            if line.startswith('VmRSS:'):
                return int(line.split()[1])
    return 0


def children(pid):
    """Return {pid: module} of the vts processes below ``pid``."""
    out = subprocess.run(['ps', '-eo', 'pid,ppid,args'], capture_output=True, text=True).stdout
    found = {}
    for line in out.splitlines()[1:]:
        fields = line.split(None, 2)
        if len(fields) == 3 and int(fields[1]) == pid and ' -m ' in fields[2]:
            found[int(fields[0])] = fields[2].split(' -m ')[1].split()[0]
    return found


class Soak:
    """``vts up --processes`` + ``vts record`` + a driver that integrates the true energy."""

    def __init__(self, domain):
        """Start nothing yet."""
        self.domain = domain
        self.directory = tempfile.mkdtemp(prefix='bench_soak_')
        self.bag = os.path.join(self.directory, 'bag')
        self.up = self.recorder = None

    def start(self, driver):
        """Bring the graph up, start recording, send the sine, switch the adaptation on."""
        self.up = subprocess.Popen(vts('up', '--processes', '--rt-priority', '50'),
                                   env=env(self.domain), stdout=subprocess.DEVNULL,
                                   stderr=subprocess.DEVNULL)
        driver.wait_for_graph()
        self.recorder = subprocess.Popen(vts('record', self.bag), env=env(self.domain),
                                         stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
        driver.wait_for_recorder()
        driver.send([{'amplitude_deg': 5, 'frequency': 1.6}])
        driver.spin(3.0)
        driver.enable()

    def stop(self):
        """SIGINT the recorder, then the graph (by PID); wait for them."""
        for child in (self.recorder, self.up):
            if child is not None and child.poll() is None:
                child.send_signal(signal.SIGINT)
                try:
                    child.wait(timeout=60)
                except subprocess.TimeoutExpired:
                    child.kill()
                    child.wait()


def soak(minutes, domain):
    """Run the soak and print its figures."""
    from driver import Driver
    from truth_meter import TruthMeter
    run, driver = Soak(domain), Driver(domain)
    meter = TruthMeter(driver.node)
    steal_before = host_steal_ms()
    try:
        run.start(driver)
        start_trips = int(driver.sim_values().get('watchdog_trips', 0))
        timeline = [(start_trips, host_steal_ms(), 'start')]   # per second: trips, steal, what
        # the first minute settles; memory, trips and energy are judged over at least one more
        for second in range(int(round(max(minutes, 2.0) * 60.0))):
            mark = len(driver.history)
            driver.spin(1.0)
            if second == 59:             # memory and energy are measured from the first minute
                processes = {**children(run.up.pid), run.recorder.pid: 'vts record'}
                first = {pid: rss_kb(pid) for pid in processes}
                meter.reset()
            sim = driver.sim_values()
            timeline.append((int(sim.get('watchdog_trips', 0)), host_steal_ms(), (
                f'trips drive {sim.get("watchdog_trips_drive")} bearing '
                f'{sim.get("watchdog_trips_bearing")}, link controller answer max '
                f'{max(maxima(driver.history[mark:], LINK, "compute_max_ms"), default=0):.1f}'
                f' ms, command latency max {sim.get("command_latency_window_max_ms")} ms, '
                f'deadline misses {sim.get("deadline_misses")}')))
        last = {pid: rss_kb(pid) for pid in processes}
        values = driver.sim_values()
        stolen = host_steal_ms() - steal_before
        faults = [name for name, v in driver.diagnostics.items() if v.get('faults', '0') != '0']
    finally:
        run.stop()
        driver.close()
    print(f'== soak: {minutes:g} min real time, processes, SCHED_FIFO 50, recorder on ==')
    for pid, name in processes.items():
        growth = last[pid] / max(first[pid], 1) - 1.0
        print(f'  {name:40s} RSS {first[pid] / 1024:6.1f} -> {last[pid] / 1024:6.1f} MiB '
              f'({100 * growth:+.1f} %, target <= +10 %)')
    print(f'  watchdog trips {values.get("watchdog_trips")} (target 0; {start_trips} of them '
          f'in the start-up: graph, recorder, sine, adaptation on), faults {faults or 0}, '
          f'deadline misses {values.get("deadline_misses")} of {values.get("periods")}, host '
          f'steal {stolen:.0f} ms (the VM stopped: see realtime_runs.host_steal_ms)')
    trips_beside_steal(timeline)
    gapless_and_energy(run.bag, meter)


def trips_beside_steal(timeline):
    """Print the host's steal time around each second in which the watchdog tripped."""
    trips = np.diff([t for t, _, _ in timeline])
    steal = np.diff([s for _, s, _ in timeline])
    around = [float(steal[max(0, i - 1):i + 2].sum()) for i in np.nonzero(trips)[0]]
    for i in np.nonzero(trips)[0]:
        print(f'  second {i + 1} after the start-up: {timeline[i + 1][2]}')
    print(f'  seconds with a watchdog trip: {len(around)}; host steal in each (and the '
          f'seconds beside it): {[round(a) for a in around]} ms; in a median second '
          f'{float(np.median(steal)) if steal.size else math.nan:.0f} ms, '
          f'{int(np.count_nonzero(steal >= 20))} seconds with >= 20 ms')


def gapless_and_energy(bag, meter):
    """Print whether the bag's states are gapless and vts energy beside the live figure."""
    from vts_control.analysis.bag_energy import analyse
    from vts_control.bag.reader import read_joint_topics
    data = read_joint_topics(bag)
    stamps = np.round(data['joint_states'][0] * 1000).astype(np.int64)
    gaps = np.diff(stamps) - 1
    print(f'  bag: {stamps.size} states, {int(np.sum(gaps))} missing (target 0) in '
          f'{int(np.count_nonzero(gaps))} gaps, longest {int(gaps.max(initial=0))} ms')
    report = analyse(data, period=0.625)
    live = meter.energy_per_oscillation(0.625)
    span = np.array([o.true_mechanical for o in report.oscillations
                     if meter.start <= o.start and o.start + 0.625 <= meter.end], dtype=float)
    known = span[np.isfinite(span)]
    from_bag = float(np.mean(known)) if known.size else math.nan
    print(f'  mechanical energy per oscillation: vts energy {from_bag:.5f} J, live '
          f'{live:.5f} J ({100 * (from_bag / live - 1):+.2f} %), over {known.size} of '
          f'{span.size} oscillations (the rest have no ground truth in the bag)')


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


SIM, LINK = '/vts/vts_sim_node', '/vts/link_controller'


def maxima(history, name, key):
    """Return the float values of ``key`` in the diagnostics of ``name`` in ``history``."""
    return [float(values.get(key, 'nan')) for source, values in history if source == name]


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


def big_documents(domain, repeats=5, modes=(False, True)):
    """
    Send a 10,000-point trajectory and a 1 MB document while tracking; print the latencies.

    Each send's seconds (until both answers, and the diagnostics second after) are set
    beside the 3 quiet seconds just before it: the maximum of the command latency per second
    in each, per send, and the median over the sends (this machine's quiet seconds alone
    reach several milliseconds now and then). The UDP datagrams the kernel dropped at a full
    receive buffer meanwhile (machine-wide) are counted too.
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
        pairs, answers, drops = [], [], 0
        try:
            driver.wait_for_graph()
            driver.send([{'amplitude_deg': 5, 'frequency': 1.6}])
            publisher = driver.node.create_publisher(JointTrajectory, '/vts/trajectory', 10)
            driver.wait(lambda: publisher.get_subscription_count() > 0, 10.0, 'no listener')
            driver.spin(3.0)
            for _ in range(repeats):
                quiet = window_maxima(driver, 3.0)
                mark, count, dropped = len(driver.history), len(driver.answers), \
                    udp_receive_drops()
                publisher.publish(trajectory)
                driver.publisher.publish(String(data=document))
                driver.wait(lambda: len(driver.answers) >= count + 2, 60.0, 'no answers')
                driver.spin(2.2)        # the diagnostics second of the answers is complete
                drops += udp_receive_drops() - dropped
                pairs.append((quiet, driver.history[mark:]))
                answers = driver.answers[count:count + 2]
        finally:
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
        print(f'    UDP datagrams dropped at a full receive buffer during the sends: {drops}',
              flush=True)
        print('    (target: the sends delay no command by more than 1 ms)', flush=True)


def stall(domain, seconds=0.5):
    """SIGSTOP the link controller for ``seconds`` while tracking; print what it did."""
    from driver import Driver
    from truth_meter import TruthMeter
    up = subprocess.Popen(vts('up', '--processes', '--rt-priority', '50'), env=env(domain),
                          stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    driver = Driver(domain)
    meter = TruthMeter(driver.node)
    try:
        driver.wait_for_graph()
        driver.send([{'amplitude_deg': 5, 'frequency': 1.6}])
        driver.spin(4.0)
        steady = meter.peak_torque()
        link = [p for p, name in children(up.pid).items() if name.endswith('link_controller')][0]
        meter.reset()
        os.kill(link, signal.SIGSTOP)          # a child of the vts up started here
        time.sleep(seconds)                    # the stall itself
        os.kill(link, signal.SIGCONT)
        driver.spin(4.0)
        print(f'  link controller stopped {seconds:g} s: torque peak {meter.peak_torque():.2f} '
              f'N*m (steady {steady:.2f}), link within {math.degrees(meter.peak_link()):.2f} '
              f'deg (limit 65), tracking error in the last second '
              f'{math.degrees(meter.last_error()):.3f} deg; faults: '
              f'{driver.diagnostics.get("/vts/link_controller", {}).get("faults")}')
    finally:
        driver.close()
        up.send_signal(signal.SIGINT)
        up.wait(timeout=60)


if __name__ == '__main__':
    sys.exit('run bench/bench_realtime.py (--soak MINUTES)')
