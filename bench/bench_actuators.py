"""
Two actuators in real time on this machine: what each bring-up gives, and what it leaves.

``vts up --actuators a,b`` with the recorder, ``/a`` running the Figure 9 scenario and ``/b``
the Figure 10 dual sine (adaptation on after 4 s), in composed and processes mode, with
SCHED_FIFO (``--rt-priority 50``; in processes each actuator's pair on a CPU of its own, the
default, and with ``--rt-cpu off``) and without. Printed per run: the share of the machine's
CPU left idle while it ran, and per actuator the figures of ``bench_realtime.py`` (periods
on time, applied next period, latency, energy and tracking from the bag against one
actuator in lock-step with the latency model). The driver is a user's node on normal
scheduling beside the graph: a run it cannot command prints FAILED and why.

    python bench/bench_actuators.py [--variants composed-rt,processes-rt,...]
"""

import argparse
import os
import sys
import time

sys.path.insert(0, os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))

from bench_realtime import compare, figures, realtime_row  # noqa: E402
from domains import bench_domain  # noqa: E402
from realtime_runs import analyse_bag, cpu_ticks, keep, lockstep_run, RealtimeRun  # noqa: E402

DOMAIN = bench_domain(0, 8)            # as bench_realtime.py: never run beside it
ACTUATORS = {'/a': 'figure9', '/b': 'figure10'}
#: variant: (processes, SCHED_FIFO priority, more ``vts up`` arguments)
VARIANTS = {
    'composed-rt': (False, 50, ()),
    'processes-rt': (True, 50, ()),          # each pair on a CPU of its own (the default)
    'processes-rt-cpu-off': (True, 50, ('--rt-cpu', 'off')),
    'composed-normal': (False, 0, ()),
    'processes-normal': (True, 0, ()),
}


def idle_ticks():
    """Return the idle time of every CPU so far, in clock ticks (idle + iowait)."""
    ticks = cpu_ticks()
    return ticks[3] + ticks[4]


class TimedRun(RealtimeRun):
    """A :class:`RealtimeRun` that also measures the machine's idle share over the run."""

    def run_actuators(self, *args, **kwargs):
        """Run as the base does; remember the share of the CPUs' time left idle."""
        idle, began = idle_ticks(), time.monotonic()
        try:
            return super().run_actuators(*args, **kwargs)
        finally:
            wall = time.monotonic() - began
            self.idle_share = (idle_ticks() - idle) / os.sysconf('SC_CLK_TCK') / (
                wall * os.cpu_count())


def main():
    """Run each variant and print it."""
    parser = argparse.ArgumentParser(description=__doc__.split('\n\n')[0])
    parser.add_argument('--variants', default=','.join(VARIANTS),
                        help=f'comma-separated, of {", ".join(VARIANTS)}')
    args = parser.parse_args()
    references = {}
    for name in sorted(set(ACTUATORS.values())):
        references[name] = analyse_bag(lockstep_run(name, DOMAIN)[0])
        print(f'lock-step, one actuator, {name}: {figures(references[name])}', flush=True)
    for variant in args.variants.split(','):
        processes, priority, up_args = VARIANTS[variant]
        run = TimedRun('', DOMAIN, processes, priority=priority, up_args=up_args,
                       actuators=ACTUATORS)
        began = time.monotonic()
        try:
            bag, values, enabled_at = run.run_actuators()
        except Exception as error:     # noqa: B902 - a failed run is a figure too
            print(f'== {variant}: FAILED after {time.monotonic() - began:.0f} s '
                  f'({type(error).__name__}: {error}); CPU idle '
                  f'{100 * getattr(run, "idle_share", float("nan")):.0f} %', flush=True)
            keep(run.directory)
            continue
        print(f'== {variant}: CPU idle {100 * run.idle_share:.0f} % of {os.cpu_count()} '
              f'CPUs over the run', flush=True)
        for namespace, name in ACTUATORS.items():
            try:
                result = analyse_bag(bag, enabled_at[namespace], namespace)
            except Exception as error:     # noqa: B902 - an empty bag is a figure too
                print(f'  {namespace} ({name}): no figures from the bag ({error})')
                continue
            kind = 'rt' if priority else 'normal'
            print(f'  {namespace} ({name}): {figures(result)}\n'
                  f'      {realtime_row(values[namespace])}\n'
                  f'      {compare(result, references[name], kind)}', flush=True)


if __name__ == '__main__':
    main()
