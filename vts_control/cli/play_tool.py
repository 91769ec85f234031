"""``vts play BAG``: republish recorded topics (filter, time range, rate factor)."""

import os
import time

from vts_control.cli.common import finite_float, positive_float, UsageError


def add_parser(subparsers):
    """Register ``vts play``."""
    parser = subparsers.add_parser(
        'play', help='republish the topics of a bag (e.g. to run the tone estimator on it)',
        description='Publish the recorded CDR bytes of BAG again, paced by their bag time '
                    'scaled by --rate, optionally only some topics and a time window.')
    parser.add_argument('bag')
    parser.add_argument('--topics', nargs='+', default=None, help='only these topics')
    parser.add_argument('--start', type=finite_float, default=0.0,
                        help='s from the bag start (0)')
    parser.add_argument('--end', type=finite_float, default=None,
                        help='s from the bag start (end)')
    parser.add_argument('--rate', type=positive_float, default=1.0,
                        help='playback speed factor (1.0)')
    parser.add_argument('--wait-for-subscribers', type=positive_float, default=None,
                        metavar='S', help='first wait up to S s until every topic has a '
                        'matched subscriber')
    parser.set_defaults(run=run)
    return parser


def run(args):
    """Play the bag."""
    from contextlib import closing
    from pathlib import Path

    import rclpy
    from rclpy.qos import QoSProfile
    from vts_control.bag.errors import BagError
    from vts_control.bag.reader import open_bag
    from vts_control.nodes.recorder import message_class
    if args.end is not None and args.end <= args.start:
        raise UsageError(f'time range {args.start:g}..{args.end:g} s is empty or inverted')
    try:
        path, reader = open_bag(Path(args.bag))
    except BagError as error:
        raise UsageError(str(error)) from None
    context = rclpy.Context()
    rclpy.init(context=context)
    node = rclpy.create_node(f'vts_play_{os.getpid()}', context=context)
    published = {}
    try:
        with closing(reader):          # opened by open_bag
            connections = [c for c in reader.connections
                           if args.topics is None or c.topic in args.topics]
            missing = set(args.topics or ()) - {c.topic for c in connections}
            if missing:
                raise UsageError(f'{path}: no topic {sorted(missing)[0]} in the bag')
            publishers = {c.topic: node.create_publisher(message_class(c.msgtype), c.topic,
                                                         QoSProfile(depth=100))
                          for c in connections}
            if args.wait_for_subscribers:
                deadline = time.monotonic() + args.wait_for_subscribers
                while time.monotonic() < deadline and not all(
                        p.get_subscription_count() > 0 for p in publishers.values()):
                    time.sleep(0.02)
            t0 = reader.start_time
            wall0 = None
            for connection, timestamp, raw in reader.messages(connections=connections):
                offset = (timestamp - t0) * 1e-9
                if args.end is not None and offset > args.end:
                    break                  # in time order: the rest is later still
                if offset < args.start:
                    continue
                if wall0 is None:
                    wall0 = time.monotonic() - (offset - args.start) / args.rate
                delay = wall0 + (offset - args.start) / args.rate - time.monotonic()
                if delay > 0:
                    time.sleep(delay)      # pacing the output, not waiting for a result
                publishers[connection.topic].publish(bytes(raw))
                published[connection.topic] = published.get(connection.topic, 0) + 1
    finally:
        node.destroy_node()
        context.try_shutdown()
    print('published ' + ', '.join(f'{t}: {n}' for t, n in sorted(published.items())))
    return 0
