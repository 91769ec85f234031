"""``vts up``: start the node set without launch, composed or as one process per node."""

import argparse
import os

from vts_control.bringup.placement import AUTO, OFF
from vts_control.cli.common import positive_float, UsageError


def add_parser(subparsers):
    """Register ``vts up``."""
    parser = subparsers.add_parser(
        'up', help='start the node set (simulator + controllers) without launch',
        description='Start the graph from config, wait until every topic edge is matched, '
                    'start the clock, run until Ctrl-C / SIGTERM.')
    mode = parser.add_mutually_exclusive_group()
    mode.add_argument('--composed', dest='processes', action='store_false', default=False,
                      help='all nodes in this process (default)')
    mode.add_argument('--processes', dest='processes', action='store_true',
                      help='one process per node, as ros2 run starts them')
    parser.add_argument('--lockstep', action='store_true',
                        help='lock-step simulated time (/clock); default: real time')
    add_namespace_arguments(parser, several=True)
    parser.add_argument('--params', metavar='[NS=]FILE', action='append', default=[],
                        help='ROS parameter file: for every actuator, or NS=FILE for the '
                             'actuator in namespace NS only (repeatable)')
    parser.add_argument('--restart', type=int, default=0, metavar='N',
                        help='restart a node that dies, up to N times (processes mode)')
    parser.add_argument('--duration', type=positive_float, default=None, metavar='S',
                        help='stop after S seconds of wall time (real time: with a summary)')
    parser.add_argument('--rt-priority', type=int, default=0, metavar='N',
                        help='SCHED_FIFO priority 1-99 for the 1 kHz path where the OS grants '
                             'it (0: normal scheduling)')
    parser.add_argument('--rt-cpu', type=rt_cpu, default=AUTO, metavar='C',
                        help='processes mode: run the simulator and the link controller on CPU '
                             "C together (each further actuator's on the next lower CPU), the "
                             'stiffness controllers on the other CPUs; auto (default): the last '
                             'CPU, on SCHED_FIFO with 2 CPUs or more; off: every node anywhere')
    parser.add_argument('--cpu-latency', type=latency, default=None, metavar='US',
                        help="with --rt-priority in real time: hold the CPUs' wake-up latency "
                             'at US microseconds while the graph runs (Linux PM QoS, '
                             '/dev/cpu_dma_latency, root only; 0: idle CPUs poll instead of '
                             'sleeping; off, the default: the kernel chooses)')
    parser.add_argument('--health-every', type=positive_float, default=2.0, metavar='S',
                        help='period of the live health line in real time (2 s)')
    parser.set_defaults(run=run)
    return parser


def add_namespace_arguments(parser, several=False, default=None):
    """
    Add ``--namespace NS`` (repeatable when ``several``; and ``--actuators a,b``).

    ``default``: its value when not given (``argparse.SUPPRESS`` on a sub-form's parser, so
    that one given before the form stands).
    """
    parser.add_argument('--namespace', action='append' if several else 'store',
                        default=([] if several else None) if default is None else default,
                        metavar='NS',
                        help="the actuator's namespace (default /vts)"
                             + ('; repeat for several actuators' if several else ''))
    if several:
        parser.add_argument('--actuators', metavar='A,B', default=None,
                            help='several actuators in namespaces /A, /B, ...')


def namespaces_from(args):
    """Return the normalized namespaces asked for (default ``/vts``), refusing bad ones."""
    from vts_control.nodes.topics import DEFAULT_NAMESPACE, normalize_namespace
    names = [] if args.namespace is None else args.namespace
    names = [names] if isinstance(names, str) else list(names)    # one, or repeated
    for name in names:
        if not name.strip():
            raise UsageError(f'--namespace {name!r}: give a namespace (e.g. /vts)')
    if getattr(args, 'actuators', None) is not None:
        given = [n.strip() for n in args.actuators.split(',')]
        if not all(given):
            raise UsageError(f'--actuators {args.actuators!r}: each name between the commas '
                             f'must be given (e.g. a,b)')
        names += given
    try:
        result = [normalize_namespace(n) for n in names] or [DEFAULT_NAMESPACE]
    except ValueError as error:
        raise UsageError(str(error)) from None
    if len(set(result)) != len(result):
        raise UsageError(f'namespaces {result} repeat one: each actuator needs its own')
    return tuple(result)


def latency(text):
    """Parse ``--cpu-latency``: whole microseconds, or ``off`` (None)."""
    if text == 'off':
        return None
    try:
        return int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f'{text!r} is neither whole microseconds nor off')


def rt_cpu(text):
    """Parse ``--rt-cpu``: a CPU number, ``auto`` or ``off``."""
    if text in (AUTO, OFF):
        return text
    try:
        return int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f'{text!r} is neither a CPU number, auto nor off')


def _params(args, namespaces):
    shared, own = None, {}
    from vts_control.nodes.topics import normalize_namespace
    for entry in args.params:
        namespace, sep, path = entry.rpartition('=')
        if not os.path.isfile(path):
            raise UsageError(f'parameter file {path!r} does not exist')
        if not sep:
            if shared is not None:
                raise UsageError('give one shared --params FILE (and NS=FILE per actuator)')
            shared = path
            continue
        namespace = normalize_namespace(namespace)
        if namespace not in namespaces:
            raise UsageError(f'--params {entry}: {namespace} is not one of the actuators '
                             f'{", ".join(namespaces)}')
        own[namespace] = path
    return shared, own


def run(args):
    """Bring the graph up in the chosen mode."""
    from vts_control.bringup.launcher import run_composed, run_processes, UpOptions
    from vts_control.nodes.cpu_latency import held_cpu_latency
    if args.restart < 0:
        raise UsageError(f'restart {args.restart} must be >= 0')
    if args.restart and not args.processes:
        raise UsageError(f'--restart {args.restart} restarts node processes: it needs '
                         f'--processes (a composed graph is one process)')
    namespaces = namespaces_from(args)
    shared, own = _params(args, namespaces)
    options = UpOptions(args.processes, args.lockstep, namespaces, shared, own, args.restart,
                        args.duration, args.rt_priority, args.rt_cpu, args.health_every)

    def log(text):
        print(f'vts up: {text}', flush=True)
    bound = args.cpu_latency
    if bound is not None and (not args.rt_priority or args.lockstep):
        log(f'--cpu-latency {bound}: the wake-up latency is held with --rt-priority in real '
            'time only; not held')
        bound = None
    with held_cpu_latency(bound, log):
        return (run_processes if args.processes else run_composed)(options, log)
