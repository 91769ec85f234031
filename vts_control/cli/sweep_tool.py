"""``vts sweep``: energy per oscillation versus frequency at fixed stiffness (Figure 11)."""

import math
import os

import numpy as np

from vts_control.cli.common import (
    add_output_argument, add_params_argument, check_range, finite_float, load_params,
    output_dir, print_json, UsageError)
from vts_control.cli.map_tool import check_amplitude
from vts_control.core.energy import CONVENTIONS, LOSS_CASES
from vts_control.core.energy_map import compute_energy_map
from vts_control.core.natural_dynamics import antiresonance_frequency


def add_parser(subparsers):
    """Register ``vts sweep``."""
    parser = subparsers.add_parser(
        'sweep', help='energy per oscillation versus frequency at fixed stiffness (Figure 11)',
        description='Energy per oscillation of a sine versus its frequency at fixed K_s, and '
                    'the frequency of its minimum next to the antiresonance of eq. (2).')
    parser.add_argument('--stiffness', type=finite_float, nargs='+', default=[75.0, 150.0],
                        help='stiffness values in N*m/rad (75 150)')
    parser.add_argument('--f-min', type=finite_float, default=1.0, help='Hz (1.0)')
    parser.add_argument('--f-max', type=finite_float, default=3.0, help='Hz (3.0)')
    parser.add_argument('--f-step', type=finite_float, default=0.001, help='Hz (0.001)')
    parser.add_argument('--amplitude-deg', type=finite_float, default=10.0,
                        help='link amplitude in degrees (10)')
    parser.add_argument('--case', choices=tuple(LOSS_CASES), default='all',
                        help='loss case (all)')
    parser.add_argument('--convention', choices=CONVENTIONS, default='abs')
    parser.add_argument('--json', action='store_true', help='print the result as JSON')
    add_params_argument(parser)
    add_output_argument(parser, 'vts_sweep')
    parser.set_defaults(run=run)
    return parser


def run(args):
    """Sweep each stiffness, write the PNG, print each minimum."""
    for value in args.stiffness:
        if value <= 0.0:
            raise UsageError(f'stiffness {value:g} N*m/rad must be > 0')
    frequency = np.array(check_range('frequency', args.f_min, args.f_max, args.f_step, 'Hz'))
    amplitude = check_amplitude(args.amplitude_deg)
    config = load_params(args)
    out = output_dir(args.out)
    energies, rows = {}, []
    for stiffness in args.stiffness:
        result = compute_energy_map(config.model, np.array([stiffness]), frequency, amplitude,
                                    (args.case,), args.convention)
        energy = result.energy[args.case][:, 0]
        energies[stiffness] = energy
        best = int(np.argmin(energy))
        f_a = float(antiresonance_frequency(stiffness, config.model)) / (2.0 * math.pi)
        rows.append({'stiffness': stiffness, 'minimum_frequency_hz': float(frequency[best]),
                     'minimum_energy_j': float(energy[best]), 'antiresonance_hz': f_a,
                     'relative_deviation': float(frequency[best]) / f_a - 1.0})
    from vts_control.analysis.figures import plot_sweep
    png = plot_sweep(frequency, energies, config.model, os.path.join(out, 'sweep.png'),
                     args.case)
    np.savez_compressed(os.path.join(out, 'sweep.npz'), frequency=frequency,
                        stiffness=np.array(args.stiffness),
                        energy=np.array([energies[k] for k in args.stiffness]))
    if args.json:
        print_json({'case': args.case, 'convention': args.convention,
                    'amplitude_deg': args.amplitude_deg, 'minima': rows, 'files': [png]})
    else:
        for row in rows:
            print(f'K_s = {row["stiffness"]:g} N*m/rad: minimum {row["minimum_energy_j"]:.4g} J '
                  f'at {row["minimum_frequency_hz"]:.3f} Hz; antiresonance '
                  f'{row["antiresonance_hz"]:.3f} Hz ({100 * row["relative_deviation"]:+.2f} %)')
        print(f'wrote {png}')
    return 0
