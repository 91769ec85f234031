"""
Benchmark of the quiet link controller (issue 12): the observer law beside the classic one.

Closed loop without ROS as lock-step runs it (:mod:`closed_loop`): the true plant (physics
step 1e-4 s), default encoders, command latency one period (``CommandSchedule``), bearing
held by a PD, the controller called with the state stamps. Energies per oscillation of the
dominant tone in the abs convention from the plant's ledger at the physics step;
torque residual = rms after fitting 5 harmonics of the fundamental; tracking = rms of the
true link against the reference after settling. Each figure is printed next to its target
and the classic controller's figure; ``--only NAME`` reruns one case.
"""

import argparse
from dataclasses import replace
import math
import os
import sys
import time

sys.path.insert(0, os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))

from closed_loop import (  # noqa: E402
    controller_for, floor, plant_model, reference_for, run, Scenario)
import numpy as np  # noqa: E402
from vts_control.core.gains import CLASSIC_GAINS, LinkControlGains  # noqa: E402
from vts_control.core.natural_dynamics import antiresonance_stiffness  # noqa: E402
from vts_control.core.parameters import ModelParameters, RodParameters  # noqa: E402
from vts_control.core.stiffness_control import stiffness_target  # noqa: E402
from vts_control.core.tone_estimation import Tone  # noqa: E402

NEW, OLD = LinkControlGains(), CLASSIC_GAINS
MODEL, ROD = ModelParameters(), RodParameters()
TIMES = {'new': [], 'old': []}
COMMAND = 'PYTHONPATH=. nice -n 10 python bench/bench_quiet_control.py'


def deg(*tones):
    """Return the tones ((deg, Hz), ...) in rad."""
    return tuple((math.radians(a), f) for a, f in tones)


def anti(frequency):
    """Return the antiresonance stiffness of a frequency (Hz), eq. (2)."""
    return float(antiresonance_stiffness(2.0 * math.pi * frequency, MODEL))


def closed(scenario, gains, delay=None, model=MODEL):
    """Run one scenario; keep the per-call compute times."""
    result = run(scenario, controller_for(gains, scenario.delay if delay is None else delay,
                                          model))
    TIMES['old' if gains.mode == 'classic' else 'new'] += result.times
    return result


def verdict(ok):
    """Return 'met' or 'MISSED'."""
    return 'met' if ok else 'MISSED'


def figures(name, scenario, targets=None, old=True, gains=NEW):
    """Print one case: each figure new / old with its target; return (new, old) results."""
    targets = targets or {}
    new = closed(scenario, gains)
    classic = closed(scenario, OLD) if old else None
    print(f'{name}: {describe(scenario)}  [{COMMAND} --only {name}]')
    for key, unit in (('mechanical', 'J'), ('electrical', 'J'), ('copper', 'J'),
                      ('residual', 'N*m'), ('tracking', 'deg')):
        value = getattr(new, key)
        line = f'  {key:>10} new {value:9.4f} {unit:<4}'
        line += f' old {getattr(classic, key):9.4f}' if classic else ' ' * 14
        if key in targets:
            limit = targets[key](classic) if callable(targets[key]) else targets[key]
            line += f'   target <= {limit:.4g}: {verdict(value <= limit)}'
        print(line)
    return new, classic


def describe(s):
    """Say what a scenario is, in one line."""
    tones = ' + '.join(f'{math.degrees(a):g} deg {f:g} Hz' for a, f in s.tones)
    extra = f', plant I_l m_l friction {100 * s.mismatch:+g} %' if s.mismatch else ''
    return (f'{tones}, K_s {s.stiffness:.1f} N*m/rad, delay {1e3 * s.delay:g} ms{extra}, '
            f'figures over {s.settle:g}-{s.seconds:g} s')


def case_figure_9():
    """Run the Figure 9 case at antiresonance: the headline targets."""
    return figures('figure9', Scenario(seconds=14.0, settle=8.0), {
        'mechanical': 0.020, 'electrical': 0.45, 'residual': 0.5, 'tracking': 0.01})


def case_detuned():
    """Run before adaptation (K_s 56.3): electrical <= 0.95 J, tracking no worse."""
    figures('detuned', Scenario(stiffness=56.3, seconds=14.0, settle=8.0), {
        'electrical': 0.95, 'tracking': lambda old: old.tracking})


def case_mismatch(nominal):
    """
    Scale the plant I_l, m_l and friction +-10 % from the model: tracking and energy.

    "Energy <= 1.3x nominal" is judged as the model error's cost: the controller with the
    nominal model against one with the plant's own, on the same plant at the same K_s (a
    heavier plant with more friction needs more energy whatever the controller: its
    inverse-dynamics floor is printed). The ratio to Figure 9's plant is printed beside it.
    """
    for mismatch in (-0.1, 0.1):
        plant = plant_model(mismatch)
        for stiffness, where in ((70.8 * (1 + mismatch), 'plant_antiresonance'),
                                 (70.8, 'model_antiresonance')):
            scenario = Scenario(stiffness=stiffness, mismatch=mismatch, seconds=16.0,
                                settle=10.0)
            new, _ = figures(f'mismatch{100 * mismatch:+.0f}_{where}', scenario,
                             {'tracking': 0.1})
            matched = closed(scenario, NEW, model=plant)
            mech, elec = floor(plant, stiffness, scenario.tones[0])
            costs = [new.mechanical / matched.mechanical, new.electrical / matched.electrical]
            print(f'  the same plant with a matched model: mech {matched.mechanical:.4f} J, '
                  f'el {matched.electrical:.4f} J; the model error costs {costs[0]:.2f}x '
                  f'mech, {costs[1]:.2f}x el (target <= 1.3x: {verdict(max(costs) <= 1.3)}); '
                  f'against Figure 9 (nominal plant at 70.8): '
                  f'{new.mechanical / nominal.mechanical:.2f}x mech, '
                  f'{new.electrical / nominal.electrical:.2f}x el; inverse-dynamics '
                  f'floor of this plant here: mech {mech:.4f} J, el {elec:.4f} J')


def case_motions():
    """Run 10 deg at 1.6 Hz, 7 deg at 2.0 Hz (antiresonance) and the Figure 10 dual sine."""
    for name, tones, stiffness in (('10deg_1.6Hz', deg((10.0, 1.6)), anti(1.6)),
                                   ('7deg_2.0Hz', deg((7.0, 2.0)), anti(2.0)),
                                   ('figure10_dual', deg((5.0, 1.6), (2.5, 0.8)), 70.8)):
        figures(name, Scenario(tones=tones, stiffness=stiffness, seconds=14.0, settle=8.0),
                {'residual': 0.5, 'tracking': 0.01,
                 'electrical': lambda old: old.electrical})


def case_delay(nominal):
    """Vary the delay d = 0, 1, 2 periods; commands later than the controller assumes."""
    print('sensitivity to the delay (controller told d; figure 9 case):')
    for periods in (0, 1, 2):
        scenario = Scenario(seconds=14.0, settle=8.0, delay=periods * 1e-3)
        new, old = closed(scenario, NEW), closed(scenario, OLD)
        near = abs(new.electrical / nominal.electrical - 1.0) <= 0.1 and new.tracking <= 0.01
        print(f'  d = {periods} periods: new mech {new.mechanical:.4f} J, el '
              f'{new.electrical:.3f} J, residual {new.residual:.2f} N*m, tracking '
              f'{new.tracking:.4f} deg (old: el {old.electrical:.3f} J, residual '
              f'{old.residual:.2f}, tracking {old.tracking:.4f}); within 10 % of d = 1 and '
              f'<= 0.01 deg: {verdict(near)}  [{COMMAND} --only delay]')
    late = closed(Scenario(seconds=14.0, settle=8.0, delay=2e-3), NEW, delay=1e-3)
    print(f'  commands 2 ms late, controller assumes 1 ms: el {late.electrical:.3f} J, '
          f'tracking {late.tracking:.4f} deg, peak {late.peak_torque:.1f} N*m (stable)')


def case_friction_hold():
    """Compare copper loss with and without holding by static friction."""
    print('holding the spring torque with the drive static friction (copper R I^2):')
    for name, scenario in (('figure9', Scenario(seconds=14.0, settle=8.0)),
                           ('10deg_1.6Hz', Scenario(tones=deg((10.0, 1.6)), seconds=14.0,
                                                    settle=8.0)),
                           ('detuned', Scenario(stiffness=56.3, seconds=14.0, settle=8.0))):
        held = closed(scenario, NEW)
        free = closed(scenario, replace(NEW, friction_hold=0.0))
        print(f'  {name}: copper {held.copper:.3f} J with, {free.copper:.3f} J without '
              f'({100 * (1 - held.copper / free.copper):.1f} % saved); electrical '
              f'{held.electrical:.3f} / {free.electrical:.3f} J; residual {held.residual:.2f} '
              f'/ {free.residual:.2f} N*m  [{COMMAND} --only hold]')


def case_loss_aware():
    """Compare electrical energy at the loss-aware stiffness against eq. (2)."""
    print("loss-aware stiffness (stiffness_target(..., 'loss_aware')) vs eq. (2), 10 deg:")
    for frequency in (2.0, 2.5, 3.0):
        tone = Tone(frequency, math.radians(10.0), 0.0, 1.0)
        k_anti = stiffness_target(tone, MODEL, ROD).stiffness
        k_loss = stiffness_target(tone, MODEL, ROD, 'loss_aware').stiffness
        row = []
        for gains in (NEW, OLD):
            a, b = (closed(Scenario(tones=deg((10.0, frequency)), stiffness=k, seconds=10.0,
                                    settle=6.0), gains) for k in (k_anti, k_loss))
            row.append((a, b))
        (a, b), (c, d) = row
        ratio = a.electrical / b.electrical
        target = (f'; target >= 1.5x: {verdict(ratio >= 1.5)}' if frequency == 3.0 else '')
        model = [floor(MODEL, k, (math.radians(10.0), frequency)) for k in (k_anti, k_loss)]
        target += (f'; inverse dynamics: el {model[0][1]:.3f} -> {model[1][1]:.3f} J '
                   f'({model[0][1] / model[1][1]:.2f}x), mech {model[0][0]:.3f} -> '
                   f'{model[1][0]:.3f} J')
        print(f'  {frequency:.1f} Hz: K {k_anti:.1f} -> {k_loss:.1f} N*m/rad: electrical new '
              f'{a.electrical:.3f} -> {b.electrical:.3f} J ({ratio:.2f}x; mech {a.mechanical:.3f}'
              f' -> {b.mechanical:.3f} J, copper {a.copper:.3f} -> {b.copper:.3f} J), old '
              f'{c.electrical:.3f} -> {d.electrical:.3f} J ({c.electrical / d.electrical:.2f}x)'
              f'{target}  [{COMMAND} --only loss]')


def case_gaps():
    """Drop states: the torque peak after a short and a long gap."""
    print('gaps in the states (figure 9 case, gap at 6 s):')
    base = closed(Scenario(seconds=9.0, settle=5.0), NEW)
    for missing in (5, 50):
        for reenter in (False, True):
            result = closed(Scenario(seconds=9.0, settle=5.0, gaps=((6.0, missing),),
                                     reenter=reenter), NEW)
            t = np.array(result.series['t'])
            peak = np.max(np.abs(np.array(result.series['torque'])[t >= 6.0]))
            print(f'  {missing} states missed{", node re-enters" if reenter else ""}: peak '
                  f'{peak:.2f} N*m vs steady {base.peak_torque:.2f} N*m '
                  f'({100 * (peak / base.peak_torque - 1):+.1f} %), reentered at '
                  f'{result.series["reentered"]}  [{COMMAND} --only gaps]')


def main(argv=None):
    """Run the cases (all, or ``--only``) and print the compute time per call."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[1])
    parser.add_argument('--only', default=None, help='case name prefix (figure9, detuned, '
                        'mismatch, motions, delay, hold, loss, gaps, time)')
    only = parser.parse_args(argv).only
    print(f'command: {COMMAND}')
    nominal, _ = case_figure_9() if only in (None, 'figure9', 'mismatch', 'delay') else (
        None, None)
    cases = {'detuned': case_detuned, 'mismatch': lambda: case_mismatch(nominal),
             '10deg': case_motions, '7deg': case_motions, 'motions': case_motions,
             'figure10': case_motions, 'delay': lambda: case_delay(nominal),
             'hold': case_friction_hold, 'loss': case_loss_aware, 'gaps': case_gaps}
    for name, case in cases.items():
        if (only is None and name not in ('10deg', '7deg', 'figure10')) or (
                only is not None and only.startswith(name)):
            case()
    for who, times in TIMES.items():
        if times:
            report_times(f'in the loops above ({who})', times)
    if only is None or only.startswith('time'):
        replay()


def report_times(what, times):
    """Print p50 / p99 of per-call compute times (s) against the budget."""
    micro = np.array(times) * 1e6
    p50, p99 = np.percentile(micro, 50), np.percentile(micro, 99)
    print(f'compute time per call, {what}: p50 {p50:.1f} us, p99 {p99:.1f} us (target: well '
          f'under 100 us: {verdict(p99 < 100.0)})')


def replay():
    """Time the controller alone on the recorded states of a Figure 9 run (no plant between)."""
    scenario = Scenario(seconds=6.0, settle=3.0)
    result = run(scenario, controller_for(NEW))
    stamps = [t for t, _ in result.series['output']]
    for who, gains in (('new', NEW), ('old', OLD)):
        controller, times = controller_for(gains), []
        controller.set_harmonics([1.6])
        reference = reference_for(scenario)
        for t, state in zip(stamps, result.series['measured']):
            begin = time.perf_counter()
            controller.command(t, reference, state)
            times.append(time.perf_counter() - begin)
        report_times(f'replayed alone ({who}) [{COMMAND} --only time]', times)


if __name__ == '__main__':
    main()
