"""
One run of the Figure 9 / Figure 10 scenario in a given bring-up, recorded and analysed.

Lock-step runs are ``vts demo`` with a scenario file (composed, the recorder in the start
gate). Real-time runs are ``vts up`` (composed or processes, optionally on SCHED_FIFO) with
``vts record`` beside it, driven by this process's node over the topics as a user would:
the multisine at once, the adaptation switched on 4 s later. Every process started here is
ended by its PID. Each run's bag and logs go to a directory of its own under the temporary
directory, removed when the benchmark ends (a bag of a real-time run is 30-60 MB) unless
:func:`keep` kept it (a failed run) or ``VTS_BENCH_KEEP=1`` keeps them all.
"""

import atexit
import json
import os
import shutil
import signal
import subprocess
import sys
import tempfile
import time

import numpy as np

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
if ROOT not in sys.path:
    sys.path.insert(0, ROOT)
from vts_control.nodes.transport import ensure_localhost_discovery  # noqa: E402, I100
NAMESPACE = '/vts'
ENABLE_AT, SETTLE, SPAN = 4.0, 3.0, 8.0        # s: adaptation on, then settle, then measure
SCENARIOS = {
    'figure9': [{'amplitude_deg': 5, 'frequency': 1.6}],
    'figure10': [{'amplitude_deg': 5, 'frequency': 1.6}, {'amplitude_deg': 2.5, 'frequency': 0.8}],
}


_made = []             # the run directories this process made, removed at its exit


def run_directory(name):
    """Return a new directory for one run of scenario ``name``."""
    directory = tempfile.mkdtemp(prefix=f'bench_rt_{name}_')
    _made.append(directory)
    return directory


def keep(directory):
    """Keep ``directory`` after the benchmark ends (say where it is)."""
    if directory in _made:
        _made.remove(directory)
    print(f'      (its bag and logs are kept in {directory})', flush=True)


@atexit.register
def _remove_run_directories():
    if os.environ.get('VTS_BENCH_KEEP') == '1':
        return
    for directory in _made:
        shutil.rmtree(directory, ignore_errors=True)


def host_steal_ms():
    """
    Return the CPU time the host took from this VM so far (ms, all CPUs; nan if unknown).

    The ``steal`` column of ``/proc/stat``: time a virtual CPU was ready but the hypervisor
    ran something else. While it grows, every thread here is stopped, SCHED_FIFO or not, so
    a deadline missed then is the host's, not the graph's.
    """
    try:
        return 1e3 * cpu_ticks()[7] / os.sysconf('SC_CLK_TCK')
    except (OSError, IndexError, ValueError):
        return float('nan')


def cpu_ticks():
    """
    Return the machine's CPU time so far by kind, in clock ticks, all CPUs together.

    The ``cpu`` line of ``/proc/stat``: user, nice, system, idle, iowait, irq, softirq,
    steal, ...
    """
    with open('/proc/stat', encoding='ascii') as stream:
        return [int(field) for field in stream.readline().split()[1:]]


def steal_split(timeline):
    """
    Split the deadline misses by whether the host stole CPU in their reporting interval.

    ``timeline``: the simulator's reports, (periods, misses, host steal ms) cumulative, about
    1 s apart. Return (misses, periods) in the intervals whose steal grew and (misses,
    periods) in the others: the host's share of the misses beside the graph's own.
    """
    stolen, calm = [0, 0], [0, 0]
    for (p0, m0, s0), (p1, m1, s1) in zip(timeline, timeline[1:]):
        part = stolen if s1 > s0 else calm
        part[0] += m1 - m0
        part[1] += p1 - p0
    return tuple(stolen), tuple(calm)


def env(domain):
    """
    Environment of every child: this checkout, its own domain, DDS on loopback.

    ``python -m`` would put its working directory first on its path: children start in
    ``cwd=ROOT``, and ``PYTHONSAFEPATH`` keeps their own children (the node processes of
    ``vts up``) from it too.
    """
    environ = {**os.environ, 'PYTHONPATH': ROOT, 'PYTHONSAFEPATH': '1',
               'ROS_DOMAIN_ID': str(domain)}
    ensure_localhost_discovery(environ)
    return environ


def vts(*args):
    """Return the argv of a ``vts`` subcommand run from this checkout."""
    return [sys.executable, '-m', 'vts_control.cli.main', *args]


def scenario_file(name, directory, delay):
    """Write the lock-step scenario of ``name`` (and a parameter file for ``delay``)."""
    path = os.path.join(directory, f'{name}.yaml')
    document = {'name': name, 'description': f'{name} for bench_realtime',
                'initial': {'stiffness': 56.3}, 'duration': 1.0 + ENABLE_AT + SETTLE + SPAN,
                'events': [{'at': 0.05, 'multisine': {'components': SCENARIOS[name]}},
                           {'at': 0.05 + ENABLE_AT, 'adaptation': True}]}
    with open(path, 'w', encoding='utf-8') as stream:
        json.dump(document, stream)
    params = os.path.join(directory, 'delay.yaml')
    with open(params, 'w', encoding='utf-8') as stream:
        stream.write('/**:\n  ros__parameters:\n    lockstep:\n'
                     f'      command_delay: {delay}\n')
    return path, params


def lockstep_run(name, domain, delay=1e-3):
    """Run the scenario in lock-step (``vts demo``); return the bag directory."""
    directory = run_directory(name)
    scenario, params = scenario_file(name, directory, delay)
    command = vts('demo', '--scenario', scenario, '--out', directory, '--params', params)
    subprocess.run(command, env=env(domain), cwd=ROOT, check=True, capture_output=True,
                   timeout=600)
    return os.path.join(directory, 'bag'), {}, None


class RealtimeRun:
    """``vts up`` + ``vts record`` + this process's driver node, for one scenario."""

    def __init__(self, name, domain, processes, priority=0, hog=False, up_args=(),
                 actuators=None):
        """
        Remember the run; :meth:`run` starts it.

        ``up_args``: more ``vts up`` arguments; ``actuators``: {namespace: scenario name} for
        several actuators (default: ``name`` in ``/vts``).
        """
        self.name, self.domain, self.processes = name, domain, processes
        self.actuators = dict(actuators or {NAMESPACE: name})
        self.priority, self.hog, self.up_args = priority, hog, tuple(up_args)
        self.directory = run_directory(name)
        self.bag = os.path.join(self.directory, 'bag')
        self.children, self.up = [], None       # every child; the vts up among them

    def start(self, argv, **kwargs):
        """
        Start a child of the run; :meth:`stop` ends it by its PID.

        Its output goes to ``child_N.log`` in the run's directory: a pipe nobody reads fills
        after some minutes of ``vts up``'s live lines, and then the child waits on it.
        """
        log = os.path.join(self.directory, f'child_{len(self.children)}.log')
        with open(log, 'w', encoding='utf-8') as output:
            child = subprocess.Popen(argv, env=env(self.domain), cwd=ROOT, stdout=output,
                                     stderr=subprocess.STDOUT, **kwargs)
        self.children.append(child)
        return child

    def bring_up(self, driver, detuned=True):
        """
        Start the hog (if asked), ``vts up`` and ``vts record``; return the recorder.

        ``detuned``: the bearing starts at 15 mm, as in lock-step (else at its default).
        Returns once ``driver`` sees the graph and the recorder.
        """
        if self.hog:              # a busy loop pinned to core 0
            self.start([sys.executable, '-c', 'while True: pass'],
                       preexec_fn=lambda: os.sched_setaffinity(0, {0}))
        named = [a for ns in self.actuators for a in ('--namespace', ns)]
        up = vts('up', '--processes' if self.processes else '--composed', *named)
        if detuned:
            params = os.path.join(self.directory, 'start.yaml')
            with open(params, 'w', encoding='utf-8') as stream:
                stream.writelines(f'{ns}/vts_sim_node:\n  ros__parameters:\n    initial:\n'
                                  f'      bearing_position: {15.0 / 56.3!r}\n'
                                  for ns in self.actuators)
            up += ['--params', params]
        if self.priority:
            up += ['--rt-priority', str(self.priority)]
        self.up = self.start(up + list(self.up_args))
        driver.wait_for_graph()
        recorder = self.start(vts('record', self.bag, *named))
        driver.wait_for_recorder()
        return recorder

    def run(self, duration=ENABLE_AT + SETTLE + SPAN + 2.0):
        """Run; return (bag, the sim's last diagnostics + host_steal_ms, enabled at)."""
        bag, values, enabled_at = self.run_actuators(duration)
        (namespace,) = self.actuators
        return bag, values[namespace], enabled_at[namespace]

    def run_actuators(self, duration=ENABLE_AT + SETTLE + SPAN + 2.0):
        """Run; return (bag, {namespace: its sim's diagnostics...}, {namespace: enabled at})."""
        from driver import Driver
        steal = host_steal_ms()
        driver = None
        try:
            driver = Driver(self.domain, tuple(self.actuators))
            recorder = self.bring_up(driver)
            for namespace, name in self.actuators.items():
                driver.send(SCENARIOS[name], namespace=namespace)
            driver.spin(ENABLE_AT)
            enabled_at = {namespace: driver.enable(namespace) for namespace in self.actuators}
            driver.spin(duration - ENABLE_AT)
            recorder.send_signal(signal.SIGINT)
            recorder.wait(timeout=60)
            stolen = host_steal_ms() - steal
            values = {ns: {**driver.sim_values(ns), 'host_steal_ms': stolen,
                           'steal_split': steal_split(driver.sim_timeline[ns])}
                      for ns in self.actuators}
            return self.bag, values, enabled_at
        finally:
            if driver is not None:
                driver.close()
            self.stop()

    def stop(self, timeout=20.0):
        """End every child by its PID: SIGINT, then SIGKILL what is left after ``timeout`` s."""
        for child in reversed(self.children):
            if child.poll() is None:
                child.send_signal(signal.SIGINT)
        deadline = time.monotonic() + timeout
        for child in self.children:
            try:
                child.wait(timeout=max(0.1, deadline - time.monotonic()))
            except subprocess.TimeoutExpired:
                child.kill()
                child.wait()


def analyse_bag(bag, enabled_at=None, namespace=NAMESPACE):
    """Energy per oscillation and tracking RMS over the measured span of an actuator's bag."""
    from vts_control.analysis.bag_energy import analyse
    from vts_control.bag.reader import read_joint_topics
    data = read_joint_topics(bag, namespace)
    report = analyse(data)
    start = (enabled_at if enabled_at is not None else report.enabled_at) + SETTLE
    span = [o for o in report.oscillations if start <= o.start <= start + SPAN - report.period]
    mean = {key: float(np.mean([getattr(o, key) for o in span]))
            for key in ('mechanical', 'electrical', 'true_mechanical', 'true_electrical')}
    # the reference and the truth at the stamps both carry (no interpolation)
    truth_t, _, truth_p, _, _ = data['ground_truth']
    ref_t, _, ref_p, _, _ = data['link_reference']
    truth = dict(zip(np.round(truth_t * 1e6).astype(np.int64), truth_p[:, 0]))
    error = np.array([q - truth[k] for k, q in zip(np.round(ref_t * 1e6).astype(np.int64),
                                                   ref_p[:, 0])
                      if k in truth and start <= k * 1e-6 < start + SPAN])
    mean['tracking_deg'] = float(np.degrees(np.sqrt(np.mean(error ** 2))))
    mean['oscillations'] = len(span)
    states_t = data['joint_states'][0]
    steps = np.round(np.diff(states_t) * 1000).astype(int)
    mean['missing_states'] = int(np.sum(steps[steps > 1] - 1))
    _, names, values, _, _ = data['stiffness/state']
    mean['bearing_fault'] = bool(np.any(values[:, names.index('fault')] > 0.0))
    return mean
