"""
Real time that holds (issue 10): the closed loop at 1 kHz against lock-step, in one run.

For the Figure 9 scenario (5 deg at 1.6 Hz from K_s 56.3, adaptation on after 4 s) and the
Figure 10 dual sine, each of: lock-step composed (with the command-latency model, and
without it for comparison), real time composed and real time processes, with SCHED_FIFO
(``--rt-priority 50``; in processes the simulator and the link controller on the last CPU,
``vts up``'s default there, and also with ``--rt-cpu off``), without it (normal user
rights), and without it beside a CPU hog on one core; the recorder runs in every case and
every figure comes from its bag (measured energies, the simulator's truth next to them).
Printed per run: the simulator's periods on time, the share of states whose command was
applied at the next tick, the command latency p50 / p99 / max, watchdog trips, the energy
per oscillation (mechanical, electrical) and the tracking RMS over 8 s after the stiffness
settled, each ratio to lock-step next to its target. ``--soak MINUTES`` adds the long
real-time run (processes, recorder on): memory of every process, watchdog trips, a gapless
bag, ``vts energy`` against the live figure.

    python bench/bench_realtime.py [--quick] [--soak 10 [--soak-composed] [--soak-only]
        [--soak-rt-cpu-off]]
"""

import argparse
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))

from domains import bench_domain  # noqa: E402
from realtime_runs import analyse_bag, keep, lockstep_run, RealtimeRun  # noqa: E402
from vts_control.bringup.launcher import UpOptions  # noqa: E402
from vts_control.bringup.placement import first_pair_cpu  # noqa: E402

DOMAIN = bench_domain(0, 8)
TARGETS = {'rt': (1.2, 1.5), 'unpinned': (1.2, 1.5), 'normal': (1.5, None),
           'hog': (2.0, None)}
LABELS = {'rt': 'SCHED_FIFO 50', 'unpinned': 'SCHED_FIFO 50, --rt-cpu off',
          'normal': 'normal scheduling', 'hog': 'normal + CPU hog'}
#: extra ``vts up`` arguments of a variant
UP_ARGS = {'unpinned': ('--rt-cpu', 'off')}


def label(processes, variant):
    """Say which run it is (processes on SCHED_FIFO: where ``vts up`` puts the pair)."""
    cpu = first_pair_cpu(UpOptions(processes=processes), 50, os.sched_getaffinity(0)) if (
        variant == 'rt') else None
    return (f'real time {"processes" if processes else "composed"}, {LABELS[variant]}'
            + (f' (the pair on CPU {cpu}, the default)' if cpu is not None else ''))


def realtime_row(values):
    """Return the loop's own figures, from the simulator's diagnostics."""
    periods = int(values.get('periods', 0))
    misses = int(values.get('deadline_misses', 0))
    on_time = 1.0 - misses / max(1, periods)
    return (f'on time {100 * on_time:6.2f} % (>= 99.9; lateness p99 '
            f'{values.get("lateness_p99_ms")} ms), applied next period '
            f'{100 * float(values.get("answered_in_time", "nan")):6.2f} % (>= 99.5), latency '
            f'p50 {values.get("command_latency_p50_total_ms")} p99 '
            f'{values.get("command_latency_p99_total_ms")} max '
            f'{values.get("command_latency_max_ms")} ms, watchdog trips '
            f'{values.get("watchdog_trips")}, host steal {values.get("host_steal_ms", 0):.0f} ms'
            + split_row(values.get('steal_split')))


def split_row(split):
    """Say how many of the misses fell in seconds the host stole CPU, and the rest's share."""
    if not split:
        return ''
    (stolen, stolen_periods), (calm, calm_periods) = split
    return (f'\n      deadline misses in the {stolen_periods / 1000:.0f} s the host stole CPU: '
            f'{stolen}; in the other {calm_periods / 1000:.0f} s: {calm} (on time '
            f'{100 * (1 - calm / max(1, calm_periods)):.2f} %)')


def figures(result):
    return (f'mech {result["mechanical"]:.4f} J (true {result["true_mechanical"]:.4f}), elec '
            f'{result["electrical"]:.3f} J, tracking {result["tracking_deg"]:.4f} deg, '
            f'missing states {result["missing_states"]}'
            + (', THE BEARING FAULTED' if result['bearing_fault'] else ''))


def compare(result, reference, variant):
    """Ratios to lock-step and the verdict against the variant's targets."""
    energy_limit, tracking_limit = TARGETS[variant]
    keys = ('mechanical', 'electrical', 'tracking_deg')
    ratios = {key: result[key] / reference[key] for key in keys}
    ok = ratios['mechanical'] <= energy_limit and ratios['electrical'] <= energy_limit and (
        tracking_limit is None or ratios['tracking_deg'] <= tracking_limit)
    return (f'ratio to lock-step: mech {ratios["mechanical"]:.2f}, elec '
            f'{ratios["electrical"]:.2f} (<= {energy_limit:g}), tracking '
            f'{ratios["tracking_deg"]:.2f}' + (f' (<= {tracking_limit:g})' if tracking_limit
                                               else '') + (' met' if ok else ' MISSED'))


def main():
    """Run the matrix and print it."""
    parser = argparse.ArgumentParser(description=__doc__.split('\n\n')[0])
    parser.add_argument('--quick', action='store_true', help='Figure 9 only, no CPU hog')
    parser.add_argument('--soak', type=float, default=0.0, metavar='MINUTES')
    parser.add_argument('--soak-composed', action='store_true',
                        help='the soak in one process (default: processes, as ros2 run)')
    parser.add_argument('--soak-only', action='store_true', help='the soak alone')
    parser.add_argument('--soak-rt-cpu-off', action='store_true',
                        help='the soak with --rt-cpu off (processes: every node on every CPU)')
    args = parser.parse_args()
    scenarios = ['figure9'] if args.quick else ['figure9', 'figure10']
    variants = ['rt', 'normal'] if args.quick else ['rt', 'normal', 'hog']
    for name in [] if args.soak_only else scenarios:
        print(f'== {name} ==', flush=True)
        reference = analyse_bag(lockstep_run(name, DOMAIN)[0])
        print(f'  lock-step composed, latency model 1 ms: {figures(reference)}', flush=True)
        ideal = analyse_bag(lockstep_run(name, DOMAIN, delay=0.0)[0])
        print(f'  lock-step composed, no latency (over-promises): {figures(ideal)}', flush=True)
        for processes in (False, True):
            for variant in variants + (['unpinned'] if processes else []):
                name_of_run = label(processes, variant)
                run = RealtimeRun(name, DOMAIN, processes,
                                  priority=0 if variant in ('normal', 'hog') else 50,
                                  hog=variant == 'hog', up_args=UP_ARGS.get(variant, ()))
                try:
                    bag, values, enabled_at = run.run()
                    result = analyse_bag(bag, enabled_at)
                except Exception as error:     # noqa: B902 - a failed run is a figure too
                    print(f'  {name_of_run}: FAILED ({type(error).__name__}: {error})', flush=True)
                    keep(run.directory)
                    continue
                print(f'  {name_of_run}: {figures(result)}\n      {realtime_row(values)}\n'
                      f'      {compare(result, reference, variant)}', flush=True)
    from realtime_documents import big_documents
    from realtime_soak import soak, stall
    if not args.soak_only:
        print('== big documents while tracking (real time, SCHED_FIFO 50) ==', flush=True)
        big_documents(DOMAIN)
        print('== a stalled link controller (real time, processes) ==', flush=True)
        stall(DOMAIN)
    if args.soak:
        soak(args.soak, DOMAIN, args.soak_composed,
             UP_ARGS['unpinned'] if args.soak_rt_cpu_off else ())


if __name__ == '__main__':
    main()
