"""
A/B of two checkouts in real time, in a balanced order (issue 10's shares at their edge).

One real-time run of ``bench_realtime``'s scenario (``RealtimeRun``: ``vts up`` with the
recorder and the driver) per slot, alternately from this checkout (A) and another one (B,
e.g. a ``git worktree`` with the change), in the order A B B A repeated: on this 2-core host
the share of commands applied in the next period drifts by about 1 % over a few minutes
with no software change (2026-12-24: 99.21-99.82 % for one code over eight runs), so runs
in the order A B A B credit the drift to a variant. Printed per run and then per variant
(median and range): periods on time, applied next period, command latency p50 / p99 / max,
energy per oscillation and tracking. Each run is its own process, with the checkout's own
code for every child.

    python bench/ab_realtime.py OTHER_CHECKOUT [--scenario figure10] [--composed]
        [--rounds 2] [--priority 50]
"""

import argparse
import json
import os
import statistics
import subprocess
import sys

HERE = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
ORDER = ('A', 'B', 'B', 'A')
KEYS = ('on_time', 'applied', 'p50', 'p99', 'max', 'mechanical', 'electrical', 'tracking_deg')


def one_run(tree, scenario, composed, priority):
    """Run one scenario with ``tree``'s code; return its figures as a dict."""
    # every child runs ``python -m``, which puts its working directory first on its path
    # (before PYTHONPATH): from the other checkout, B's graph ran A's code
    os.chdir(tree)
    sys.path[:0] = [tree, os.path.join(tree, 'bench')]
    from domains import bench_domain
    from realtime_runs import analyse_bag, RealtimeRun
    run = RealtimeRun(scenario, bench_domain(0, 8), not composed, priority=priority)
    bag, values, enabled_at = run.run()
    result = analyse_bag(bag, enabled_at)
    periods = max(1, int(values.get('periods', 0)))
    return {'on_time': 100.0 * (1.0 - int(values.get('deadline_misses', 0)) / periods),
            'applied': 100.0 * float(values.get('answered_in_time', 'nan')),
            'p50': float(values.get('command_latency_p50_total_ms', 'nan')),
            'p99': float(values.get('command_latency_p99_total_ms', 'nan')),
            'max': float(values.get('command_latency_max_ms', 'nan')),
            'steal_ms': float(values.get('host_steal_ms', 0.0)),
            **{key: float(result[key]) for key in ('mechanical', 'electrical', 'tracking_deg')}}


def spawn(tree, args):
    """Run :func:`one_run` in a process of its own; return its figures (None: it failed)."""
    argv = [sys.executable, os.path.abspath(__file__), '--one', tree, '--scenario',
            args.scenario, '--priority', str(args.priority)] + (
        ['--composed'] if args.composed else [])
    done = subprocess.run(argv, capture_output=True, text=True, check=False)
    lines = [line for line in done.stdout.splitlines() if line.startswith('{')]
    if done.returncode or not lines:
        print(f'    run failed (exit {done.returncode}): {done.stderr.strip()[-300:]}')
        return None
    return json.loads(lines[-1])


def row(figures):
    """One run's figures on one line."""
    return (f'on time {figures["on_time"]:6.2f} %, applied next period {figures["applied"]:6.2f}'
            f' %, latency p50 {figures["p50"]:.3f} p99 {figures["p99"]:.3f} max '
            f'{figures["max"]:.2f} ms, mech {figures["mechanical"]:.4f} J, elec '
            f'{figures["electrical"]:.3f} J, tracking {figures["tracking_deg"]:.4f} deg, '
            f'host steal {figures["steal_ms"]:.0f} ms')


def summary(name, runs):
    """Median and range of each figure over a variant's runs."""
    cells = []
    for key in KEYS:
        values = [r[key] for r in runs]
        cells.append(f'{key} {statistics.median(values):.4g} ({min(values):.4g}..'
                     f'{max(values):.4g})')
    return f'  {name} ({len(runs)} runs): ' + ', '.join(cells)


def main():
    """Parse the command line; run the slots; print them and the summary."""
    parser = argparse.ArgumentParser(description=__doc__.split('\n\n')[0])
    parser.add_argument('other', nargs='?', help='the checkout to compare with this one (B)')
    parser.add_argument('--scenario', default='figure10', choices=('figure9', 'figure10'))
    parser.add_argument('--composed', action='store_true', help='default: processes')
    parser.add_argument('--rounds', type=int, default=2, help='rounds of A B B A')
    parser.add_argument('--priority', type=int, default=50, help='SCHED_FIFO (0: none)')
    parser.add_argument('--one', metavar='TREE', help=argparse.SUPPRESS)
    args = parser.parse_args()
    if args.one:
        print(json.dumps(one_run(args.one, args.scenario, args.composed, args.priority)))
        return
    if not args.other:
        parser.error('the other checkout (B) is required')
    trees = {'A': HERE, 'B': os.path.abspath(args.other)}
    print(f'A = {trees["A"]}, B = {trees["B"]}; {args.scenario}, '
          f'{"composed" if args.composed else "processes"}, priority {args.priority}',
          flush=True)
    runs = {'A': [], 'B': []}
    for slot, name in enumerate(ORDER * args.rounds):
        figures = spawn(trees[name], args)
        if figures is not None:
            runs[name].append(figures)
            print(f'  {slot + 1:2d} {name}: {row(figures)}', flush=True)
    for name, results in runs.items():
        if results:
            print(summary(name, results))


if __name__ == '__main__':
    sys.path.insert(0, HERE)
    from vts_control.nodes.transport import ensure_localhost_discovery
    ensure_localhost_discovery()
    main()
