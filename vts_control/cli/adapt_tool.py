"""
``vts adapt on|off``: switch the stiffness adaptation through the enable service.

The same as ``ros2 service call NS/stiffness_controller/enable std_srvs/srv/SetBool``, for
a venv without the ``ros2`` CLI, and like every ``vts`` tool with the project's transport
profile (:mod:`vts_control.nodes.transport`): it listens on no shared-memory port. Joining a
real-time graph costs it some late ticks all the same, with or without the profile
(``bench/bench_join_stall.py``; docs/realtime.md, Transports).
"""

from std_srvs.srv import SetBool
from vts_control.cli.common import add_timeout_argument, call_services
from vts_control.cli.up_tool import add_namespace_arguments, namespaces_from
from vts_control.nodes import topics


def add_parser(subparsers):
    """Register ``vts adapt``."""
    parser = subparsers.add_parser(
        'adapt', help='switch the stiffness adaptation on or off',
        description='Call NS/stiffness_controller/enable (std_srvs/SetBool; NS = /vts by '
                    "default) and print the controller's answer. The live parameter "
                    '`enabled` follows it.')
    parser.add_argument('state', choices=('on', 'off'))
    add_namespace_arguments(parser, several=True)
    add_timeout_argument(parser)
    parser.set_defaults(run=run)
    return parser


def run(args):
    """Call the enable service of every namespace given; 0 if each said success."""
    request = SetBool.Request(data=args.state == 'on')
    refused = []

    def said(namespace, result):
        print(f'{namespace}: {result.message}', flush=True)
        refused.extend([] if result.success else [namespace])
    status = call_services('vts adapt', [
        (namespace, SetBool, topics.private(namespace, 'stiffness_controller', 'enable'), request)
        for namespace in namespaces_from(args)], args.timeout, said)
    return status or (3 if refused else 0)
