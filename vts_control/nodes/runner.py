"""The uniform ``main()`` of every node: init, spin on an EventsExecutor, clean shutdown."""

import sys

import rclpy
from rclpy.exceptions import ParameterException
from rclpy.executors import ExternalShutdownException
from rclpy.experimental import EventsExecutor
from vts_control.core.errors import VtsError


def run_node(node_class, args=None):
    """
    Create ``node_class()`` and spin it until Ctrl-C or shutdown (Jazzy idiom).

    A node whose parameters are refused at start exits with status 2 and one line.
    """
    rclpy.init(args=args)
    node = None
    try:
        node = node_class()
        executor = EventsExecutor()
        executor.add_node(node)
        executor.spin()
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    except (ValueError, VtsError, ParameterException) as error:
        print(f'{node_class.__name__}: error: {error}', file=sys.stderr)
        sys.exit(2)
    finally:
        if node is not None:
            node.destroy_node()
        rclpy.try_shutdown()
