"""``vts record``: the CLI face of ``vts_recorder`` (record the graph to an MCAP bag)."""

import os

from vts_control.cli.common import UsageError
from vts_control.cli.up_tool import add_namespace_arguments, namespaces_from


def add_parser(subparsers):
    """Register ``vts record``."""
    parser = subparsers.add_parser(
        'record', help="record an actuator's topics and /diagnostics to a rosbag2 MCAP bag",
        description='Run the vts_recorder node: raw CDR bytes, MCAP ros2 profile, finalised '
                    'on SIGINT/SIGTERM. Never overwrites an existing bag.')
    parser.add_argument('bag', help='bag directory to create')
    parser.add_argument('--topics', nargs='+', default=None, help='only these topics')
    add_namespace_arguments(parser, several=True)
    parser.add_argument('--sim-time', action='store_true',
                        help='stamp with /clock (use with a lock-step graph)')
    parser.add_argument('--report-every', type=int, default=0, metavar='N',
                        help='log the total every N messages')
    parser.add_argument('-b', '--max-bag-size', type=float, default=0.0, metavar='BYTES',
                        help='split into a new MCAP file past this size (0: never)')
    parser.add_argument('-d', '--max-bag-duration', type=float, default=0.0, metavar='S',
                        help='split into a new MCAP file past this many seconds (0: never)')
    parser.set_defaults(run=run)
    return parser


def run(args):
    """Record until a signal arrives."""
    if os.path.exists(args.bag):
        raise UsageError(f'{args.bag} already exists: the recorder never overwrites a bag')
    from vts_control.nodes.recorder import CLOSE_GRACE_S, RecorderNode
    from vts_control.nodes.runner import run_node
    namespaces = namespaces_from(args)
    ros_args = ['--ros-args', '-r', f'__ns:={namespaces[0]}', '-p', f'output:={args.bag}',
                '-p', 'namespaces:=[' + ','.join(f"'{n}'" for n in namespaces) + ']',
                '-p', f'use_sim_time:={"true" if args.sim_time else "false"}',
                '-p', f'report_every:={max(0, args.report_every)}',
                '-p', f'max_bag_size:={float(args.max_bag_size)}',
                '-p', f'max_bag_duration:={float(args.max_bag_duration)}']
    if args.topics:
        ros_args += ['-p', 'topics:=[' + ','.join(f"'{t}'" for t in args.topics) + ']']
    run_node(RecorderNode, ['vts_record'] + ros_args, exit_grace=CLOSE_GRACE_S)
    return 0
