"""``vts gains``: the link controller's designed gains and closed-loop poles at one stiffness."""

import math

from vts_control.cli.common import (
    add_params_argument, finite_float, load_params, print_json, UsageError)
from vts_control.core.gain_check import describe_loop
from vts_control.core.gains import CLASSIC_GAINS, gains_in_file, LinkControlGains, MODES
from vts_control.core.rod import stiffness_range

UNITS = {'link_angle': 'N*m/rad', 'link_velocity': 'N*m*s/rad', 'drive_angle': 'N*m/rad',
         'drive_velocity': 'N*m*s/rad', 'kp_link': '1/s^2', 'kd_link': '1/s',
         'kp_drive': 'N*m/rad', 'kd_drive': 'N*m*s/rad'}


def add_parser(subparsers):
    """Register ``vts gains``."""
    parser = subparsers.add_parser(
        'gains', help="the link controller's gains and closed-loop poles at a stiffness",
        description='Design the link controller for one stiffness K_s (gain schedule of the '
                    'sampled, delayed loop) and print the gains and the closed-loop poles: '
                    'discrete |z| and the equivalent frequency and damping, of the control '
                    'law and of the damped hold, with the delay and with the delay margin.')
    parser.add_argument('--stiffness', type=finite_float, default=None,
                        help='K_s in N*m/rad (default: the middle of the rod travel)')
    parser.add_argument('--delay', type=finite_float, default=1e-3,
                        help='command latency in s (1e-3)')
    parser.add_argument('--mode', choices=MODES, default='observer',
                        help='control law (classic: the first controller with its gains)')
    parser.add_argument('--json', action='store_true', help='print the result as JSON')
    add_params_argument(parser)
    parser.set_defaults(run=run)
    return parser


def run(args):
    """Print the designed gains and poles; bad input is one line and exit status 2."""
    config = load_params(args)
    low, high = stiffness_range(config.rod)
    middle = 0.5 * (config.rod.min_bearing_position + config.rod.max_bearing_position)
    stiffness = (config.rod.torsional_rigidity / middle if args.stiffness is None
                 else args.stiffness)
    if not low <= stiffness <= high:
        raise UsageError(f'stiffness {stiffness:g} N*m/rad is outside the rod range '
                         f'[{low:g}, {high:g}] N*m/rad')
    if not 0.0 <= args.delay <= 0.1:
        raise UsageError(f'delay {args.delay:g} s is outside the allowed range [0, 0.1] s')
    gains = CLASSIC_GAINS if args.mode == 'classic' else LinkControlGains()
    if args.params:               # the file's gains.* over the law's defaults, as the node
        gains = gains_in_file(args.params, gains)
    report = describe_loop(config.model, config.rod, gains, stiffness, args.delay)
    if args.json:
        print_json(report)
        return 0
    print(f'link controller ({gains.mode}) at K_s = {stiffness:.2f} N*m/rad, delay '
          f'{1e3 * args.delay:g} ms, period {1e3 * gains.sample_period:g} ms')
    print('feedback: ' + ', '.join(f'{name} {value:.4g} {UNITS[name]}'
                                   for name, value in report['feedback'].items()))
    if 'kalman_gain' in report:
        print('Kalman gain (per rad of link, drive innovation): ' + '; '.join(
            f'{state} {a:.4g} {b:.4g}' for state, (a, b) in zip(
                ('q_l', 'qdot_l', 'q_a', 'qdot_a', 'd_l', 'd_a'), report['kalman_gain'])))
    hold = report['hold_gains']
    print(f'damped hold: kp {hold["kp"]:.4g} N*m/rad, kd {hold["kd"]:.4g} N*m*s/rad, hold '
          f'point -{hold["link_velocity_to_hold_point"]:.4g} s * qdot_l')
    for loop in report['loops']:
        radius = loop['spectral_radius']
        print(f'{loop["loop"]}, commands {1e3 * loop["plant_delay"]:g} ms late: max |z| '
              f'{radius:.6f} ({"stable" if radius < 1.0 else "UNSTABLE"})')
        print(f'  {"|z|":>9} {"f [Hz]":>9} {"damping":>8}')
        for magnitude, frequency, damping in loop['poles']:
            if not math.isfinite(frequency):
                continue
            print(f'  {magnitude:>9.6f} {frequency:>9.3f} {damping:>8.3f}')
    return 0
