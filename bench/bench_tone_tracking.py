"""
Benchmark of the tone trackers and the stiffness schedule (issues 13 and 10), one run.

Closed loop without ROS (``bench/tone_loop.py``: plant and encoders of ``vts_sim_node``, the
link controller's control law, the tracker on the stamped reference, the scheduler of
``vts_control.core.stiffness_schedule`` with its bearing PID). Every figure is printed next
to its target, for the first release's estimator (``window``), the candidates (``notch``,
``kalman``) and the chosen one (``multires``), and with a preview (``+tones``: the
multisine's exact tones; ``+points``: 100 Hz planned points over 3 s, refreshed every 0.5 s).

1. frequency steps 2.0 -> 1.4, 1.6 -> 2.0, 1.4 -> 2.5 Hz, 7 deg, default 1 s blend;
2. a chirp 1.3 -> 2.5 Hz over 30 s, 7 deg;
3. the dual sines of Figures 7 and 10;
4. estimator error against the Cramer-Rao bound of its own window, compute cost;
5. 13 % dropped states.
"""

import math
import os
import sys

import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))

from tone_estimator_figures import accuracy_and_cost, dropped_states  # noqa: E402
from tone_loop import (  # noqa: E402
    antiresonance, chirp_command, energy_per_oscillation, Loop, MODEL, multisine,
    OracleScheduler, ROD, settle_time, sweep_floor_ratio)
from vts_control.core.stiffness_schedule import (  # noqa: E402
    ScheduleSettings, StiffnessScheduler)

METHODS = ('window', 'notch', 'kalman', 'multires')
VARIANTS = [(m, None) for m in METHODS] + [('multires', 'tones'), ('multires', 'points')]
CHOSEN = 'multires'


def label(method, preview):
    """Column name of a variant."""
    return method + (f'+{preview}' if preview else '')


def row(name, target, cells):
    """Print one table row: figure, target, then one cell per variant."""
    print(f'  {name:<30} {target:<14}' + ''.join(f'{c:>15}' for c in cells))


def header(variants):
    """Print the column names."""
    row('figure', 'target', [label(m, p) for m, p in variants])


def step_run(f1, f2, method, preview, t0, advance=0.0):
    """Run a frequency step: the new document sent 1 s ahead with ``start: t0``."""
    scheduler = StiffnessScheduler(MODEL, ROD, settings=ScheduleSettings(advance=advance))
    return Loop(method, stiffness=antiresonance(f1), preview=preview, scheduler=scheduler).run(
        [(0.0, multisine([(7, f1)])), (t0 - 1.0, multisine([(7, f2)], start=t0))], t0 + 6.0)


def steps(t0=8.0):
    """Frequency steps: settling of the actual stiffness and its span."""
    print('1. frequency steps, 7 deg: the new document sent at t0 - 1 s with start: t0 and the '
          'default 1 s blend (bearing K_s = G I_t / q_s, actual):')
    header(VARIANTS)
    for f1, f2 in ((2.0, 1.4), (1.6, 2.0), (1.4, 2.5)):
        k1, k2 = antiresonance(f1), antiresonance(f2)
        low, high = 0.98 * min(k1, k2), 1.02 * max(k1, k2)
        after_blend, after_start, inside = [], [], []
        for method, preview in VARIANTS:
            run = step_run(f1, f2, method, preview, t0)
            t, k = run['t'], run['stiffness']
            after_blend.append(settle_time(t, k, k2, 0.02, t0 + 1.0))
            after_start.append(settle_time(t, k, k2, 0.02, t0))
            span = k[t >= t0]
            inside.append((span.min(), span.max(), low <= span.min() and span.max() <= high))
        name = f'{f1} -> {f2} Hz ({k1:.1f} -> {k2:.1f})'
        row(name + ': 2 % after blend-in', f'<= {2 / f2:.2f} s (2 T)',
            [mark(v, v <= 2 / f2, 's') for v in after_blend])
        row('   2 % after t0 (for previews)', '<= 0.30 s',
            [mark(v, v <= 0.3, 's') for v in after_start])
        row(f'   span in [{low:.1f}, {high:.1f}]', 'inside',
            [f'{a:.1f}..{b:.1f}' + ('' if ok else ' OUT') for a, b, ok in inside])
    print('  with the exact tones, arriving when the new tone takes over (mid-blend, the '
          'default) or 0.2 s before it: 2 % after t0 and drive energy over [t0 - 0.5, t0 + 3] s')
    for f1, f2 in ((2.0, 1.4), (1.6, 2.0), (1.4, 2.5)):
        cells = []
        for advance in (0.0, 0.2):
            run = step_run(f1, f2, CHOSEN, 'tones', t0, advance)
            t, energy = run['t'], run['energy']
            i, j = np.searchsorted(t, [t0 - 0.5, t0 + 3.0 - 1e-3])
            cells.append(f'advance {advance:.1f} s: '
                         f'{settle_time(t, run["stiffness"], antiresonance(f2), 0.02, t0):.2f} s,'
                         f' {energy[j] - energy[i]:.2f} J')
        print(f'    {f1} -> {f2} Hz: ' + '; '.join(cells))


def mark(value, met, unit=''):
    """Format a figure with the target verdict."""
    text = 'inf' if value == math.inf else f'{value:.2f}{unit}'
    return text + ('' if met else ' MISS')


def held_energy(frequency):
    """Drive energy per oscillation (J) of a run held at the antiresonance of ``frequency``."""
    run = Loop('multires', stiffness=antiresonance(frequency), adapt_from=math.inf).run(
        [(0.0, multisine([(7, frequency)]))], 9.0)
    return energy_per_oscillation(run, 3.0, 9.0, frequency)


def chirp():
    """Print the chirp: stiffness error after 2 s of the sweep, energy against held."""
    print('2. chirp 1.3 -> 2.5 Hz over 30 s, 7 deg (after 4 s at 1.3 Hz; sweep from t = 4 s):')
    command, frequency = chirp_command(7, 1.3, 2.5, 30.0)
    variants = [(m, None) for m in METHODS] + [(CHOSEN, 'points'), ('oracle', None)]
    header(variants)
    checkpoints = (1.5, 1.8, 2.1, 2.4)
    held = {f: held_energy(f) for f in checkpoints}
    errors, ratios = [], []
    for method, preview in variants:
        oracle = OracleScheduler(frequency, math.radians(7)) if method == 'oracle' else None
        run = Loop(CHOSEN if oracle else method, stiffness=antiresonance(1.3), preview=preview,
                   scheduler=oracle).run([(0.0, command)], 34.0)
        t, k = run['t'], run['stiffness']
        err = k / antiresonance(frequency(t)) - 1.0
        late = (t >= 6.0) & (t <= 34.0)
        errors.append(float(np.max(np.abs(err[late]))))
        worst = 0.0
        for f in checkpoints:
            centre = 4.0 + (f - 1.3) / 1.2 * 30.0
            worst = max(worst, energy_per_oscillation(run, centre - 1.0, centre + 1.0, f)
                        / held[f])
        ratios.append(worst)
    row('max |K_s / K_a(f(t)) - 1|', '<= 3 %', [mark(100 * e, e <= 0.03, '%') for e in errors])
    row('energy / held at K_a (worst)', '<= 1.3', [mark(r, r <= 1.3) for r in ratios])
    floors = [sweep_floor_ratio(7, f, 1.2 / 30.0) for f in checkpoints]
    verdict = (f' (worst {max(floors):.2f}: the 1.3 target is below it)'
               if max(floors) > 1.3 else '')
    print('  the floor of the physics, inverse dynamics (5), (6) at K_a(f(t)), sweep / held: '
          + ', '.join(f'{f} Hz {r:.2f}' for f, r in zip(checkpoints, floors)) + verdict)
    print('  held at antiresonance [J/oscillation]: ' + ', '.join(
        f'{f} Hz {e:.4f}' for f, e in held.items()) + '; oracle: the scheduler told the true '
        'frequency (the best any estimate can give)')


def dual_sines(t0=6.0):
    """Figures 7 and 10: the tone chosen and the moves of the bearing."""
    print('3. dual sines: Figure 7 (10 deg at 1.6 Hz, K_s at 70.8, a second sine added at t0)'
          ' and Figure 10 (5 deg at 1.6 Hz from 56.3, adaptation on at 4 s, + 2.5 deg at '
          '0.8 Hz at 10 s):')
    variants = [(m, None) for m in METHODS]
    header(variants)
    for second in ((5, 0.8), (5, 2.4), (10, 0.8), (10, 2.4)):
        tones, moves, travel = [], [], []
        for method, _ in variants:
            run = Loop(method, stiffness=70.8).run(
                [(0.0, multisine([(10, 1.6)])),
                 (t0, multisine([(10, 1.6), second], start=t0))], t0 + 8.0)
            found = [e.tone.frequency for t, e in run['estimates'] if t > t0 + 3 and e.tone]
            tones.append(max(abs(f / 1.6 - 1.0) for f in found) if found else math.inf)
            moves.append(len([m for m in run['moves'] if m[0] > t0]))
            bearing = run['bearing'][run['t'] >= t0]
            travel.append(1e3 * float(bearing.max() - bearing.min()))
        name = f'+{second[0]} deg at {second[1]} Hz'
        row(name + ': tone off 1.6 Hz', '<= 0.5 %',
            [mark(100 * v, v <= 0.005, '%') for v in tones])
        row('   target changes after t0', '0', [mark(v, v == 0) for v in moves])
        row('   bearing travel after t0 [mm]', 'measured', [f'{v:.2f}' for v in travel])
    moves, settle, travel = [], [], []
    for method, _ in variants:
        run = Loop(method, stiffness=56.3, adapt_from=4.0).run(
            [(0.0, multisine([(5, 1.6)])),
             (10.0, multisine([(5, 1.6), (2.5, 0.8)], start=10.0))], 18.0)
        t, k = run['t'], run['stiffness']
        settle.append(settle_time(t, k, 70.82, 0.02, 4.0))
        moves.append(len(run['moves']))
        quiet = run['bearing'][t >= 4.0 + settle[-1] + 1.0]
        travel.append(1e3 * float(quiet.max() - quiet.min()) if quiet.size else math.nan)
    row('Fig. 10: 2 % after enable', 'measured', [mark(v, True, 's') for v in settle])
    row('   target changes (all)', '1 (once)', [mark(v, v == 1) for v in moves])
    row('   bearing travel after [mm]', 'measured', [f'{v:.2f}' for v in travel])


def main():
    """Run every section."""
    steps()
    chirp()
    dual_sines()
    accuracy_and_cost(METHODS)
    dropped_states(METHODS)


if __name__ == '__main__':
    main()
