"""``vts map``: energy per oscillation over a (K_s, f_d) grid, the paper's Figures 2-3."""

import math
import os

import numpy as np

from vts_control.cli.common import (
    add_output_argument, add_params_argument, check_range, finite_float, int_in, load_params,
    output_dir, print_json, Progress, UsageError)
from vts_control.core.energy import CONVENTIONS, LOSS_CASES
from vts_control.core.energy_map import compute_energy_map, summarise

SUMMARY_FREQUENCIES = (1.2, 1.6, 2.0, 2.5, 3.0, 3.5)


def add_parser(subparsers):
    """Register ``vts map``."""
    parser = subparsers.add_parser(
        'map', help='energy per oscillation over a stiffness x frequency grid (Figures 2-3)',
        description='Inverse-dynamics energy per oscillation of a sine q_l,d = A sin(2 pi f t) '
                    'for each (K_s, f_d) and each loss case; one PNG per case, the grid as NPZ.')
    parser.add_argument('--k-min', type=finite_float, default=10.0, help='N*m/rad (10)')
    parser.add_argument('--k-max', type=finite_float, default=400.0, help='N*m/rad (400)')
    parser.add_argument('--k-step', type=finite_float, default=1.0, help='N*m/rad (1)')
    parser.add_argument('--f-min', type=finite_float, default=0.2, help='Hz (0.2)')
    parser.add_argument('--f-max', type=finite_float, default=4.0, help='Hz (4.0)')
    parser.add_argument('--f-step', type=finite_float, default=0.01, help='Hz (0.01)')
    parser.add_argument('--amplitude-deg', type=finite_float, default=10.0,
                        help='link amplitude in degrees (10)')
    parser.add_argument('--cases', default=','.join(LOSS_CASES),
                        help=f'comma-separated subset of {",".join(LOSS_CASES)}')
    parser.add_argument('--convention', choices=CONVENTIONS, default='abs',
                        help='abs = integral of |P| (paper), positive, net')
    parser.add_argument('--samples', type=int_in(1, 4096), default=128,
                        help='midpoints per half period (128)')
    parser.add_argument('--json', action='store_true', help='print the summary as JSON')
    parser.add_argument('--no-plots', action='store_true', help='skip the PNG files')
    add_params_argument(parser)
    add_output_argument(parser, 'vts_map')
    parser.set_defaults(run=run)
    return parser


def check_amplitude(degrees):
    """Validate a link amplitude in degrees and return it in radians."""
    if not 0.0 < degrees <= 90.0:
        raise UsageError(f'amplitude {degrees:g} deg is outside the allowed range (0, 90] deg')
    return math.radians(degrees)


def parse_cases(text):
    """Split ``--cases`` and check every name."""
    cases = [name.strip() for name in text.split(',') if name.strip()]
    unknown = [name for name in cases if name not in LOSS_CASES]
    if not cases or unknown:
        raise UsageError(f'case {",".join(unknown) or text!r} is unknown; allowed: '
                         f'{", ".join(LOSS_CASES)}')
    return cases


def run(args):
    """Compute the map, write PNG + NPZ, print the summary."""
    stiffness = np.array(check_range('stiffness', args.k_min, args.k_max, args.k_step,
                                     'N*m/rad'))
    frequency = np.array(check_range('frequency', args.f_min, args.f_max, args.f_step, 'Hz'))
    amplitude = check_amplitude(args.amplitude_deg)
    cases = parse_cases(args.cases)
    config = load_params(args)
    out = output_dir(args.out)
    result = compute_energy_map(config.model, stiffness, frequency, amplitude, cases,
                                args.convention, args.samples, Progress('vts map'))
    np.savez_compressed(os.path.join(out, 'energy_map.npz'), stiffness=stiffness,
                        frequency=frequency, amplitude_rad=amplitude,
                        convention=args.convention, nonpassive=result.nonpassive,
                        max_actuator_speed=result.max_actuator_speed,
                        **{f'energy_{name}': energy for name, energy in result.energy.items()})
    files = [os.path.join(out, 'energy_map.npz')]
    if not args.no_plots:
        from vts_control.analysis.figures import plot_energy_map
        for case in cases:
            files.append(plot_energy_map(result, case, config.model,
                                         os.path.join(out, f'energy_map_{case}.png')))
    summary = {
        'amplitude_deg': args.amplitude_deg,
        'convention': args.convention,
        'grid': {'stiffness': [stiffness[0], stiffness[-1], stiffness.size],
                 'frequency': [frequency[0], frequency[-1], frequency.size]},
        'friction_fit_speed_limit_rad_s': result.friction_fit_speed_limit,
        'points_beyond_friction_fit': int(np.count_nonzero(result.nonpassive)),
        'cases': summarise(result, config.model, SUMMARY_FREQUENCIES),
        'files': files,
    }
    if args.json:
        print_json(summary)
    else:
        _print_table(summary)
    return 0


def _print_table(summary):
    print(f'energy per oscillation, {summary["amplitude_deg"]:g} deg, '
          f'convention {summary["convention"]}')
    print(f'{"case":<11}{"f [Hz]":>7}{"K_opt":>8}{"E_opt [J]":>11}{"K_anti":>8}'
          f'{"K_opt/K_anti":>13}{"K_mode2":>9}{"K_opt/K_mode2":>14}')
    for case, rows in summary['cases'].items():
        for row in rows:
            print(f'{case:<11}{row["frequency_hz"]:>7.2f}{row["optimal_stiffness"]:>8.0f}'
                  f'{row["energy_j"]:>11.4g}{row["antiresonance_stiffness"]:>8.1f}'
                  f'{row["ratio_to_antiresonance"]:>13.3f}{row["second_mode_stiffness"]:>9.1f}'
                  f'{row["ratio_to_second_mode"]:>14.3f}')
    print(f'{summary["points_beyond_friction_fit"]} grid points drive faster than '
          f'{summary["friction_fit_speed_limit_rad_s"]:.1f} rad/s, where the friction fit (4) '
          f'is no longer passive')
    for path in summary['files']:
        print(f'wrote {path}')
