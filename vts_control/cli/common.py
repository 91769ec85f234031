"""Helpers shared by the ``vts`` subcommands: argument checks, progress, output files."""

import argparse
import contextlib
import json
import math
import os
import sys
import time

from vts_control.core.errors import VtsError
from vts_control.core.parameters import default_config_path, load_config


class UsageError(VtsError):
    """Bad command-line input: reported as one line, exit status 2."""


def finite_float(text):
    """Argparse type: a finite float (NaN and inf are refused with the value)."""
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f'{text!r} is not a number') from None
    if not math.isfinite(value):
        raise argparse.ArgumentTypeError(f'{text!r} is not finite')
    return value


def positive_float(text):
    """Argparse type: a finite float > 0."""
    value = finite_float(text)
    if value <= 0.0:
        raise argparse.ArgumentTypeError(f'{text!r} must be > 0')
    return value


def int_in(low, high):
    """Return an argparse type: an integer in [``low``, ``high``] (refusals name both)."""
    def parse(text):
        try:
            value = int(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f'{text!r} is not an integer') from None
        if not low <= value <= high:
            raise argparse.ArgumentTypeError(f'{value} is outside [{low}, {high}]')
        return value
    return parse


def check_range(name, start, stop, step, unit, low=0.0):
    """Validate ``start..stop`` by ``step`` (inclusive) and return the grid as a list."""
    if start <= low:
        raise UsageError(f'{name} start {start:g} {unit} must be > {low:g} {unit}')
    if stop < start:
        raise UsageError(f'{name} range {start:g}..{stop:g} {unit} is inverted: '
                         f'stop must be >= start')
    if step <= 0.0:
        raise UsageError(f'{name} step {step:g} {unit} must be > 0')
    count = int(math.floor((stop - start) / step + 1e-9)) + 1
    if count > 100000:
        raise UsageError(f'{name} range {start:g}..{stop:g} by {step:g} gives {count} points; '
                         f'at most 100000 are allowed')
    return [round(start + i * step, 12) for i in range(count)]


def add_params_argument(parser):
    """Add ``--params FILE`` (the ROS parameter YAML with the model and rod sections)."""
    parser.add_argument('--params', metavar='FILE', default=None,
                        help="parameter YAML (default: the package's config/vts_params.yaml)")


def load_params(args):
    """Load the parameter file named by ``--params`` (or the default one)."""
    return load_config(args.params or default_config_path())


def add_output_argument(parser, default):
    """Add ``--out DIR`` for the files a tool writes."""
    parser.add_argument('--out', metavar='DIR', default=default,
                        help=f'output directory (default: {default})')


def output_dir(path):
    """Create the output directory, with a clear error if that is impossible."""
    try:
        os.makedirs(path, exist_ok=True)
    except OSError as error:
        raise UsageError(f'cannot create output directory {path!r}: {error.strerror}') from None
    return path


def print_json(document):
    """Print a JSON document (NaN written as null) to stdout."""
    print(json.dumps(_clean(document), indent=2))


def _clean(value):
    if isinstance(value, float) and not math.isfinite(value):
        return None
    if isinstance(value, dict):
        return {key: _clean(item) for key, item in value.items()}
    if isinstance(value, (list, tuple)):
        return [_clean(item) for item in value]
    return value


class Progress:
    """A progress bar on stderr: redrawn in place on a terminal, every 10 % otherwise."""

    def __init__(self, label, stream=None, width=30):
        self.label = label
        self.stream = stream or sys.stderr
        self.width = width
        self.tty = hasattr(self.stream, 'isatty') and self.stream.isatty()
        self._last_decile = -1

    def __call__(self, done, total):
        """Report that ``done`` of ``total`` units are finished."""
        fraction = done / total if total else 1.0
        filled = int(round(self.width * fraction))
        line = f'{self.label} [{"#" * filled}{"." * (self.width - filled)}] {100 * fraction:3.0f}%'
        if self.tty:
            self.stream.write('\r' + line + ('\n' if done >= total else ''))
        elif int(10 * fraction) > self._last_decile:
            self._last_decile = int(10 * fraction)
            self.stream.write(line + '\n')
        self.stream.flush()


@contextlib.contextmanager
def tool_node(prefix):
    """
    Yield ``(node, executor)`` of a tool's own context, node ``PREFIX_<pid>`` on it.

    Shut down after the block however it ends. rclpy is imported here, not by this module:
    the tools without ROS (maps, sweeps) do not load it.
    """
    import rclpy
    from rclpy.experimental import EventsExecutor
    context = rclpy.Context()
    rclpy.init(context=context)
    node = rclpy.create_node(f'{prefix}_{os.getpid()}', context=context)
    executor = EventsExecutor(context=context)
    executor.add_node(node)
    try:
        yield node, executor
    finally:
        executor.shutdown(timeout_sec=2.0)
        node.destroy_node()
        context.try_shutdown()


#: s a tool waits for the graph and for each answer, unless ``--timeout`` says otherwise
REPLY_TIMEOUT_S = 10.0


def add_timeout_argument(parser, given_only=False):
    """Add ``--timeout S``: how long a graph tool waits (``given_only``: no default)."""
    parser.add_argument('--timeout', type=positive_float,
                        default=argparse.SUPPRESS if given_only else REPLY_TIMEOUT_S,
                        help=f'seconds to wait for the graph and for each answer '
                             f'({REPLY_TIMEOUT_S:g})')


def call_services(tool, calls, timeout, on_answer):
    """
    Call each service of ``calls`` ((label, type, name, request)) from a tool's node, in turn.

    ``on_answer(label, response)`` hears each answer as it comes. Returns 1 if one was not
    available or did not answer within ``timeout`` s (each said in one line, the tool named),
    else 0.
    """
    from vts_control.nodes.runner import spin_until
    status = 0
    with tool_node(tool.replace(' ', '_')) as (node, executor):
        for label, kind, name, request in calls:
            client = node.create_client(kind, name)
            namespace, owner, _ = name.rsplit('/', 2)       # /ns/node/service
            if not client.wait_for_service(timeout_sec=timeout):
                print(f'{tool}: {name} is not available '
                      f'{where_else(node, owner, namespace or "/", timeout)}')
                status = 1
                continue
            reply = client.call_async(request)
            if not spin_until(executor, reply, timeout):
                print(f'{tool}: no answer from {name} within {timeout:g} s')
                status = 1
                continue
            on_answer(label, reply.result())
    return status


#: s a tool's refusal waits for the graph's node list to show the node it looked for
GRAPH_SETTLE_S = 2.0


def where_else(node, node_name, namespace, timeout):
    """
    Say where nodes named ``node_name`` run, for a tool's refusal in ``namespace`` (parenthesized).

    Elsewhere: a wrong ``--namespace`` is the likelier mistake; there: it did not answer
    within ``timeout`` s; nowhere: is the graph up?
    """
    deadline = time.monotonic() + GRAPH_SETTLE_S      # a young tool may not know them all yet
    while True:
        found = sorted({ns for name, ns in node.get_node_names_and_namespaces()
                        if name == node_name})
        if namespace in found:
            return f'({node_name} runs there but did not answer within {timeout:g} s)'
        if found:
            return f'({node_name} runs in {", ".join(found)})'
        if time.monotonic() >= deadline:
            return '(is the graph up?)'
        time.sleep(0.05)
