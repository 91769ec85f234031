"""``vts energy``: energy per oscillation from the measured data in a bag, eqs. (7), (10)."""

import math
import os

from vts_control.cli.common import finite_float, output_dir, print_json, UsageError
from vts_control.core.energy import CONVENTIONS

#: s: the --period accepted, one oscillation from 20 Hz (the trackers' band) to 100 s (a
#: period of 1e-6 s was taken and analysed for hours, window by window)
MIN_PERIOD_S, MAX_PERIOD_S = 0.05, 100.0


def add_parser(subparsers):
    """Register ``vts energy``."""
    parser = subparsers.add_parser(
        'energy', help='energy per oscillation from a recorded bag (measured data)',
        description='Mechanical (7) and electrical (10) energy per dominant period from the '
                    'measured drive current, velocity and motor power in a rosbag2 MCAP bag; '
                    'before/after the stiffness adaptation is enabled; the ground truth next '
                    'to it where the bag has it.')
    parser.add_argument('bag', help='rosbag2 directory (metadata.yaml + .mcap)')
    parser.add_argument('--convention', choices=CONVENTIONS, default='abs')
    parser.add_argument('--period', type=finite_float, default=None,
                        help='dominant period in s (default: from the dominant_tone topic)')
    parser.add_argument('--namespace', default=None, metavar='NS',
                        help='only the actuator in NS (default: every actuator in the bag)')
    parser.add_argument('--json', action='store_true', help='print the result as JSON '
                        '(several actuators: {namespace: report})')
    parser.add_argument('--plot', metavar='DIR', default=None, help='write the run figure')
    parser.set_defaults(run=run)
    return parser


def report_dict(report):
    """Return the energy report as plain data."""
    return {'period_s': report.period, 'convention': report.convention,
            'enabled_at_s': report.enabled_at, 'summary': report.summary,
            'oscillations': [vars(o) for o in report.oscillations]}


def _switch_time(report):
    """Say the switch's stamp and how far into the bag it came (real-time stamps: wall time)."""
    if report.enabled_at is None:
        return '- s (no switch in the bag)'
    into = ('' if report.first_state is None else
            f' ({report.enabled_at - report.first_state:.2f} s after the first joint state)')
    return f'{report.enabled_at} s{into}'


def format_summary(report):
    """Return the before/after table as text lines."""
    lines = [f'energy per oscillation (period {report.period:.4f} s, convention '
             f'{report.convention}); adaptation enabled at {_switch_time(report)}']
    lines.append(f'{"":<8}{"mech [J]":>10}{"true [J]":>10}{"elec [J]":>10}{"true [J]":>10}'
                 f'{"P peak [W]":>12}{"n":>4}')
    for label in ('before', 'after'):
        row = report.summary.get(label)
        if row:
            lines.append(f'{label:<8}{row["mechanical"]:>10.4f}'
                         f'{row.get("true_mechanical", math.nan):>10.4f}'
                         f'{row["electrical"]:>10.4f}{row.get("true_electrical", math.nan):>10.4f}'
                         f'{row["peak_power"]:>12.3f}{row["oscillations"]:>4}')
    if not report.summary and report.oscillations:
        mean = sum(o.mechanical for o in report.oscillations) / len(report.oscillations)
        lines.append(f'no adaptation switch in the bag; mean mechanical energy per oscillation '
                     f'{mean:.4f} J over {len(report.oscillations)} oscillations')
    if 'before' in report.summary and 'after' in report.summary:
        before, after = report.summary['before'], report.summary['after']
        for name, key in (('mechanical', 'mechanical'), ('electrical', 'electrical')):
            change = after[key] / before[key] - 1.0   # loss-aware runs trade one for the other
            if not math.isfinite(change):             # a bag without motor_state, say
                lines.append(f'{name} energy per oscillation: not in the bag')
                continue
            lines.append(f'{name} energy per oscillation '
                         f'{"reduced" if change <= 0 else "raised"} by {100 * abs(change):.1f} %')
        if 'torque_residual' in after:
            lines.append(f'drive torque command beyond 5 harmonics of the motion: before '
                         f'{before["torque_residual"]:.3f}, after '
                         f'{after["torque_residual"]:.3f} N*m rms')
    return lines


def run(args):
    """Analyse the bag (every actuator in it, or ``--namespace``) and print the results."""
    from vts_control.analysis.bag_energy import analyse
    from vts_control.bag.reader import actuators_in, read_joint_topics
    from vts_control.nodes.topics import normalize_namespace
    if args.period is not None and not MIN_PERIOD_S <= args.period <= MAX_PERIOD_S:
        raise UsageError(f'period {args.period:g} s is outside [{MIN_PERIOD_S:g}, '
                         f'{MAX_PERIOD_S:g}] s (one oscillation of the motion)')
    try:
        namespaces = ([normalize_namespace(args.namespace)] if args.namespace
                      else actuators_in(args.bag))
    except ValueError as error:
        raise UsageError(str(error)) from None
    if not namespaces:
        raise UsageError(f'{args.bag}: no actuator in the bag (no */joint_states topic)')
    reports = {}
    for namespace in namespaces:
        data = read_joint_topics(args.bag, namespace)
        try:
            reports[namespace] = analyse(data, args.convention, args.period)
        except ValueError as error:
            raise UsageError(f'{args.bag} ({namespace}): {error}') from None
        if args.plot:
            from vts_control.analysis.figures import plot_run
            name = 'run.png' if len(namespaces) == 1 else f'run{namespace.replace("/", "_")}.png'
            plot_run(data, os.path.join(output_dir(args.plot), name), f'{args.bag} {namespace}')
    if args.json:
        documents = {ns: report_dict(r) for ns, r in reports.items()}
        print_json(next(iter(documents.values())) if len(documents) == 1 else documents)
    else:
        for namespace, report in reports.items():
            if len(reports) > 1:
                print(f'actuator {namespace}:')
            print('\n'.join(format_summary(report)))
    return 0
