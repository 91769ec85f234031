"""``vts up``: start the node set without launch, composed or as one process per node."""

from vts_control.cli.common import UsageError


def add_parser(subparsers):
    """Register ``vts up``."""
    parser = subparsers.add_parser(
        'up', help='start the node set (simulator + controllers) without launch',
        description='Start the graph from config, wait until every topic edge is matched, '
                    'start the clock, run until Ctrl-C / SIGTERM.')
    mode = parser.add_mutually_exclusive_group()
    mode.add_argument('--composed', dest='processes', action='store_false', default=False,
                      help='all nodes in this process on one executor (default)')
    mode.add_argument('--processes', dest='processes', action='store_true',
                      help='one process per node, as ros2 run starts them')
    parser.add_argument('--lockstep', action='store_true',
                        help='lock-step simulated time (/clock); default: real time')
    parser.add_argument('--params', metavar='FILE', default=None,
                        help='ROS parameter file for all nodes')
    parser.add_argument('--restart', type=int, default=0, metavar='N',
                        help='restart a node that dies, up to N times (processes mode)')
    parser.add_argument('--duration', type=float, default=None, metavar='S',
                        help='stop after S seconds of wall time')
    parser.set_defaults(run=run)
    return parser


def run(args):
    """Bring the graph up in the chosen mode."""
    import os
    if args.params and not os.path.isfile(args.params):
        raise UsageError(f'parameter file {args.params!r} does not exist')
    if args.duration is not None and not args.duration > 0:
        raise UsageError(f'duration {args.duration:g} s must be > 0')
    if args.restart < 0:
        raise UsageError(f'restart {args.restart} must be >= 0')
    if args.processes:
        from vts_control.bringup.processes import run_processes
        return run_processes(args.lockstep, args.params, args.restart, args.duration,
                             log=lambda text: print(f'vts up: {text}', flush=True))
    from vts_control.bringup.composed import ComposedGraph
    graph = ComposedGraph(args.lockstep, args.params)
    try:
        missing = graph.connect()
        if missing:
            print(f'vts up: error: graph not connected: {", ".join(e.topic for e in missing)}')
            return 1
        print('vts up: graph connected (composed); clock started', flush=True)
        graph.start_clock()
        graph.run(args.duration)
    finally:
        graph.close()
    print('vts up: stopped', flush=True)
    return 0
