"""``vts rod``: the active-length <-> antiresonance map of eqs. (2) and (11), Figure 4."""

import math
import os

import numpy as np

from vts_control.cli.common import (
    add_output_argument, add_params_argument, load_params, output_dir, positive_float,
    print_json, UsageError)
from vts_control.core.natural_dynamics import antiresonance_frequency
from vts_control.core.rod import stiffness_from_length


def add_parser(subparsers):
    """Register ``vts rod``."""
    parser = subparsers.add_parser(
        'rod', help='active rod length <-> antiresonance frequency (Figure 4)',
        description='Tabulate K_s = G I_t / q_s (11) and the antiresonance (2) over the rod '
                    'travel; G I_t is the configured assumption unless calibrated.')
    parser.add_argument('--points', type=positive_float, default=19,
                        help='number of lengths between the end stops (19)')
    parser.add_argument('--json', action='store_true', help='print the table as JSON')
    add_params_argument(parser)
    add_output_argument(parser, 'vts_rod')
    parser.set_defaults(run=run)
    return parser


def rod_table(rod, model, points):
    """Rows (q_s [m], K_s [N*m/rad], f_a [Hz]) over the rod's travel."""
    length = np.linspace(rod.min_bearing_position, rod.max_bearing_position, points)
    stiffness = stiffness_from_length(length, rod)
    frequency = antiresonance_frequency(stiffness, model) / (2.0 * math.pi)
    return length, stiffness, frequency


def run(args):
    """Write the table (CSV) and the PNG; print the table."""
    points = int(args.points)
    if not 2 <= points <= 10000:
        raise UsageError(f'points {args.points:g} is outside the allowed range [2, 10000]')
    config = load_params(args)
    out = output_dir(args.out)
    length, stiffness, frequency = rod_table(config.rod, config.model, points)
    csv = os.path.join(out, 'rod_map.csv')
    np.savetxt(csv, np.column_stack([length, stiffness, frequency]), delimiter=',',
               header='active_length_m,stiffness_nm_per_rad,antiresonance_hz', comments='')
    from vts_control.analysis.figures import plot_rod_map
    fine = rod_table(config.rod, config.model, 400)
    png = plot_rod_map(fine[0], fine[2], os.path.join(out, 'rod_map.png'))
    if args.json:
        print_json({'torsional_rigidity_assumed': config.rod.torsional_rigidity,
                    'rows': [{'active_length_m': q, 'stiffness_nm_per_rad': k,
                              'antiresonance_hz': f}
                             for q, k, f in zip(length.tolist(), stiffness.tolist(),
                                                frequency.tolist())],
                    'files': [csv, png]})
    else:
        print(f'G*I_t = {config.rod.torsional_rigidity:g} N*m^2 (assumed, see config)')
        print(f'{"q_s [mm]":>9}{"K_s [N m/rad]":>15}{"f_a [Hz]":>10}')
        for q, k, f in zip(length, stiffness, frequency):
            print(f'{1e3 * q:>9.1f}{k:>15.2f}{f:>10.3f}')
        print(f'wrote {csv}\nwrote {png}')
    return 0
