"""
The long real-time runs of bench_realtime: the soak and a stalled controller.

- soak: ``vts up --processes`` (or ``--composed``) in real time with ``vts record`` for
  MINUTES, 5 deg at 1.6 Hz with adaptation on: watchdog trips and faults (none allowed), the
  memory (RSS) of every process after the first minute and at the end (growth <= 10 %), the
  bag gapless (the states, and the motor states, which a composed graph's tick hands to its
  DDS outbox), and ``vts energy`` on it against the live figure this process integrated from
  the ground truth;
- stall: the link controller is stopped (SIGSTOP) for 0.5 s and continued: peak torque, link
  excursion, and whether the sine is tracked again.
Big documents while tracking are in ``realtime_documents.py``. Every process started here is
ended by its PID.
"""

import math
import os
import signal
import subprocess
import sys
import time

import numpy as np
from realtime_runs import env, host_steal_ms, RealtimeRun, vts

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


class Soak(RealtimeRun):
    """The soak's run: ``vts up`` on SCHED_FIFO 50 + ``vts record`` + the driver's sine."""

    def __init__(self, domain, composed=False, up_args=()):
        """Start nothing yet (``up_args``: more ``vts up`` arguments)."""
        super().__init__('soak', domain, not composed, priority=50, up_args=up_args)
        self.recorder = None

    def begin(self, driver):
        """Bring the graph up, start recording, send the sine, switch the adaptation on."""
        self.recorder = self.bring_up(driver, detuned=False)
        driver.send([{'amplitude_deg': 5, 'frequency': 1.6}])
        driver.spin(3.0)
        driver.enable()


def soak(minutes, domain, composed=False, up_args=()):
    """Run the soak and print its figures; ``up_args``: more ``vts up`` arguments."""
    from driver import Driver
    from truth_meter import TruthMeter
    run, driver = Soak(domain, composed, up_args), Driver(domain)
    meter = TruthMeter(driver.node)
    steal_before = host_steal_ms()
    try:
        run.begin(driver)
        start_trips = int(driver.sim_values().get('watchdog_trips', 0))
        timeline = [(start_trips, host_steal_ms(), 'start')]   # per second: trips, steal, what
        # the first minute settles; memory, trips and energy are judged over at least one more
        for second in range(int(round(max(minutes, 2.0) * 60.0))):
            mark = len(driver.history)
            driver.spin(1.0)
            if second == 59:             # memory and energy are measured from the first minute
                processes = {**children(run.up.pid), run.recorder.pid: 'vts record'}
                if composed:
                    processes[run.up.pid] = 'vts up --composed (the graph)'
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
        run.stop(timeout=60.0)                 # the recorder closes a long bag
        driver.close()
    print(f'== soak: {minutes:g} min real time, {"composed" if composed else "processes"}, '
          f'SCHED_FIFO 50{"".join(" " + a for a in up_args)}, recorder on ==')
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
    for topic in ('joint_states', 'motor_state'):    # motor_state: one per 10 ms of stamps
        stamps = np.round(data[topic][0] * 1000).astype(np.int64) if topic in data else []
        steps = np.diff(stamps)
        every = int(np.median(steps)) if steps.size else 1
        missing = np.maximum(np.round(steps / every).astype(np.int64) - 1, 0)
        print(f'  bag {topic}: {len(stamps)} messages {every} ms apart, {int(missing.sum())} '
              f'missing (target 0) in {int(np.count_nonzero(missing))} gaps, longest step '
              f'{int(steps.max(initial=0))} ms')
    report = analyse(data, period=0.625)
    live = meter.energy_per_oscillation(0.625)
    span = np.array([o.true_mechanical for o in report.oscillations
                     if meter.start <= o.start and o.start + 0.625 <= meter.end], dtype=float)
    known = span[np.isfinite(span)]
    from_bag = float(np.mean(known)) if known.size else math.nan
    print(f'  mechanical energy per oscillation: vts energy {from_bag:.5f} J, live '
          f'{live:.5f} J ({100 * (from_bag / live - 1):+.2f} %), over {known.size} of '
          f'{span.size} oscillations (the rest have no ground truth in the bag)')


SIM, LINK = '/vts/vts_sim_node', '/vts/link_controller'


def maxima(history, name, key):
    """Return the float values of ``key`` in the diagnostics of ``name`` in ``history``."""
    return [float(values.get(key, 'nan')) for source, values in history if source == name]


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
