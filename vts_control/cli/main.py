"""Entry point of the ``vts`` command."""

import argparse
import sys

from vts_control.cli import (
    adapt_tool, bag_tool, calibrate_tool, demo_tool, energy_tool, gains_tool, map_tool,
    play_tool, record_tool, reset_tool, rod_tool, send_tool, sweep_tool, up_tool)
from vts_control.core.errors import VtsError
from vts_control.nodes.transport import ensure_localhost_discovery, use_udp_user_data

TOOLS = (map_tool, sweep_tool, rod_tool, up_tool, send_tool, adapt_tool, reset_tool,
         record_tool, energy_tool, calibrate_tool, bag_tool, play_tool, demo_tool, gains_tool)


class OneLineErrorParser(argparse.ArgumentParser):
    """An ArgumentParser that reports bad arguments as one line and exits with status 2."""

    def error(self, message):
        """Print ``prog: error: message`` (one line) and exit 2."""
        self.exit(2, f'{self.prog}: error: {message}\n')


def build_parser():
    """Return the ``vts`` parser with every tool registered."""
    parser = OneLineErrorParser(
        prog='vts',
        description='Tools of vts_control: energy maps, sweeps, the rod map, bring-up.')
    subparsers = parser.add_subparsers(dest='command', metavar='COMMAND',
                                       parser_class=OneLineErrorParser)
    subparsers.required = True
    for tool in TOOLS:
        tool.add_parser(subparsers)
    return parser


def main(argv=None):
    """Run one ``vts`` subcommand; bad input exits with status 2 and one line."""
    ensure_localhost_discovery()
    use_udp_user_data()
    parser = build_parser()
    args = parser.parse_args(argv)
    try:
        return args.run(args)
    except VtsError as error:
        print(f'vts {args.command}: error: {error}', file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        return 130


if __name__ == '__main__':
    sys.exit(main())
