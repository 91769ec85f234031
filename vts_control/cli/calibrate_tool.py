"""``vts calibrate``: measure the rod map (Figure 4) by free oscillations, through the topics."""

import os

from vts_control.cli.common import output_dir, positive_float, UsageError
from vts_control.cli.up_tool import add_namespace_arguments, namespaces_from


def add_parser(subparsers):
    """Register ``vts calibrate``."""
    parser = subparsers.add_parser(
        'calibrate', help='measure active length -> stiffness by free oscillations (Figure 4)',
        description='Run against the actuator (the driver or vts_sim_node) with no controller '
                    'running: this tool commands drive and bearing itself. Writes the table '
                    'as YAML (for stiffness_controller.calibration_file) and a PNG.')
    parser.add_argument('--positions', type=int, default=7, help='bearing positions (7)')
    parser.add_argument('--out', default='vts_calibration', help='output directory')
    parser.add_argument('--timeout', type=positive_float, default=600.0, help='seconds (600)')
    add_namespace_arguments(parser)
    parser.set_defaults(run=run)
    return parser


def run(args):
    """Run the experiment, write calibration.yaml and calibration.png."""
    import math

    import numpy as np
    import rclpy
    from rclpy.experimental import EventsExecutor
    from rclpy.parameter import Parameter
    from rclpy.task import Future
    from vts_control.analysis.figures import plot_rod_map
    from vts_control.core.calibration import save_calibration
    from vts_control.core.parameters import ModelParameters
    from vts_control.nodes.calibrator import CalibratorNode
    from vts_control.nodes.runner import spin_until
    if not 3 <= args.positions <= 50:
        raise UsageError(f'positions {args.positions} is outside the allowed range [3, 50]')
    out = output_dir(args.out)
    context = rclpy.Context()
    rclpy.init(context=context)
    namespace = namespaces_from(args)[0]
    node = CalibratorNode(context=context, namespace=namespace, parameter_overrides=[
        Parameter('positions', value=args.positions)])
    executor = EventsExecutor(context=context)
    executor.add_node(node)
    finished = Future()
    node.create_timer(0.1, lambda: node.done and not finished.done()
                      and finished.set_result(True))
    try:
        if not spin_until(executor, finished, args.timeout):
            print(f'vts calibrate: not finished within {args.timeout:g} s (is the actuator '
                  f'publishing {namespace}/joint_states?)')
            return 1
        if node.result is None:
            print(f'vts calibrate: {node.failure}')
            return 1
        table, frequencies = node.result
    finally:
        executor.shutdown(timeout_sec=2.0)
        node.destroy_node()
        context.try_shutdown()
    path = os.path.join(out, 'calibration.yaml')
    save_calibration(table, frequencies, path)
    model = ModelParameters()
    lengths = np.linspace(min(table.lengths), max(table.lengths), 200)
    fitted = np.sqrt((table.torsional_rigidity / lengths + model.gravity_stiffness)
                     / model.link_inertia) / (2 * math.pi)
    png = plot_rod_map(lengths, fitted, os.path.join(out, 'calibration.png'),
                       measured=(np.array(table.lengths), np.array(frequencies)))
    print(f'G I_t = {table.torsional_rigidity:.4f} N*m^2 (fitted); wrote {path} and {png}')
    for q, k, f in zip(table.lengths, table.stiffnesses, frequencies):
        print(f'  q_s = {1e3 * q:6.1f} mm  K_s = {k:7.2f} N*m/rad  f = {f:.4f} Hz')
    return 0
