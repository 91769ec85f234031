"""
``vts reset [link|bearing|both]``: leave a fault through the controllers' ``~/reset``.

The same as ``ros2 service call NS/link_controller/reset std_srvs/srv/Trigger`` (and
``NS/stiffness_controller/reset``), for a venv without the ``ros2`` CLI. A controller that
is not in fault answers so (``success: false``, "not in fault ..."), which is no error
here: the exit status is 0 once every controller asked has answered, 1 if one is not
reachable. What each fault does and what the reset leaves it for: docs/safety.md.
"""

from std_srvs.srv import Trigger
from vts_control.cli.common import add_timeout_argument, call_services
from vts_control.cli.up_tool import add_namespace_arguments, namespaces_from
from vts_control.nodes import topics

#: which word resets which controllers' faults
CONTROLLERS = {'link': ('link_controller',), 'bearing': ('stiffness_controller',),
               'both': ('link_controller', 'stiffness_controller')}


def add_parser(subparsers):
    """Register ``vts reset``."""
    parser = subparsers.add_parser(
        'reset', help="leave a fault: call the controllers' ~/reset",
        description='Call NS/link_controller/reset (a link fault: the drive leaves the damped '
                    'hold for a hold of the measured motion; then send a new command) and/or '
                    'NS/stiffness_controller/reset (a bearing fault: the bearing holds the '
                    "measured position), std_srvs/Trigger, and print each controller's "
                    'answer.')
    parser.add_argument('which', nargs='?', choices=tuple(CONTROLLERS), default='both',
                        help='the link controller, the stiffness controller, or both (default)')
    add_namespace_arguments(parser, several=True)
    add_timeout_argument(parser)
    parser.set_defaults(run=run)
    return parser


def run(args):
    """Call ``~/reset`` of the controllers asked, in every namespace given."""
    return call_services('vts reset', [
        (topics.resolve(namespace, node), Trigger, topics.private(namespace, node, 'reset'),
         Trigger.Request())
        for namespace in namespaces_from(args) for node in CONTROLLERS[args.which]],
        args.timeout, lambda name, result: print(f'{name}: {result.message}', flush=True))
