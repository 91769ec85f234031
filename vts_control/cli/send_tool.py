"""``vts send``: command a trajectory over topics and print the controller's answer."""

import argparse
import json
import math

from rclpy.qos import QoSProfile
from rclpy.task import Future
from std_msgs.msg import String
from trajectory_msgs.msg import JointTrajectory, JointTrajectoryPoint
from vts_control.cli.common import (
    add_timeout_argument, finite_float, tool_node, UsageError, where_else)
from vts_control.cli.up_tool import add_namespace_arguments, namespaces_from
from vts_control.nodes import topics
from vts_control.nodes.messages import duration_from_s
from vts_control.nodes.runner import spin_until
import yaml

# who takes the commands: the link controller (lock-step) or its intake process (real time)
LISTENERS = ('link_controller', 'link_controller_intake')


def add_parser(subparsers):
    """Register ``vts send`` with its sub-forms sine, multisine, file, stop."""
    parser = subparsers.add_parser(
        'send', help='send a trajectory command to the link controller',
        description='Publish a command on NS/trajectory/multisine (or NS/trajectory for '
                    'sampled points; NS = /vts by default) and print whether the link '
                    'controller accepted it.')
    forms = parser.add_subparsers(dest='form', metavar='FORM')
    forms.required = True
    sine = forms.add_parser('sine', help='one sine')
    sine.add_argument('--amplitude-deg', type=finite_float, required=True)
    sine.add_argument('--frequency', type=finite_float, required=True, help='Hz')
    sine.add_argument('--phase-deg', type=finite_float, default=0.0)
    multi = forms.add_parser('multisine', help='several tones: --tone AMPLITUDE_DEG:FREQ_HZ')
    multi.add_argument('--tone', action='append', required=True, metavar='DEG:HZ[:PHASE_DEG]')
    for form in (sine, multi):
        form.add_argument('--offset-deg', type=finite_float, default=0.0)
        form.add_argument('--ramp', type=finite_float, default=None, help='blend-in time [s]')
        form.add_argument('--duration', type=finite_float, default=None, help='s (endless)')
    document = forms.add_parser('file', help='a YAML/JSON multisine document or a sampled '
                                'trajectory (times_s, positions_deg)')
    document.add_argument('path')
    stop = forms.add_parser('stop', help='blend to a hold at the current position')
    stop.add_argument('--ramp', type=finite_float, default=None)
    _add_target_arguments(parser)
    for form in (sine, multi, document, stop):      # also after the form, as users type them
        _add_target_arguments(form, given_only=True)
    parser.set_defaults(run=run)
    return parser


def _add_target_arguments(parser, given_only=False):
    """Add ``--namespace`` and ``--timeout`` (``given_only``: without defaults, on a form)."""
    add_namespace_arguments(parser, default=argparse.SUPPRESS if given_only else None)
    add_timeout_argument(parser, given_only)


def _tone(text):
    parts = text.split(':')
    try:
        values = [float(p) for p in parts]
    except ValueError:
        raise UsageError(f'tone {text!r}: expected AMPLITUDE_DEG:FREQUENCY_HZ[:PHASE_DEG]') \
            from None
    if len(values) not in (2, 3):
        raise UsageError(f'tone {text!r}: expected AMPLITUDE_DEG:FREQUENCY_HZ[:PHASE_DEG]')
    tone = {'amplitude_deg': values[0], 'frequency': values[1]}
    if len(values) == 3:
        tone['phase_deg'] = values[2]
    return tone


def _sampled(path, data):
    """Return the file's ``times_s`` and ``positions_deg`` as floats, or refuse it (UsageError)."""
    columns = {}
    for name in ('times_s', 'positions_deg'):
        values = data.get(name)
        if not isinstance(values, list) or not all(
                isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(v)
                for v in values):
            raise UsageError(f'{path}: {name} must be a list of finite numbers, got '
                             f'{values!r:.60}')
        columns[name] = [float(v) for v in values]
    if len(columns['times_s']) != len(columns['positions_deg']):
        raise UsageError(f'{path}: {len(columns["times_s"])} times_s and '
                         f'{len(columns["positions_deg"])} positions_deg: one time per position')
    return {**data, **columns}


def build_document(args):
    """Return (topic kind, payload) for the parsed arguments."""
    if args.form == 'stop':
        return 'multisine', {'stop': True, 'ramp': args.ramp}
    if args.form == 'file':
        try:
            with open(args.path, encoding='utf-8') as stream:
                text = stream.read()
        except OSError as error:
            raise UsageError(f'cannot read {args.path!r}: {error.strerror}') from None
        try:
            data = yaml.safe_load(text)
        except yaml.YAMLError:
            return 'multisine', text          # the controller says what is wrong
        if isinstance(data, dict) and 'positions_deg' in data:
            return 'sampled', _sampled(args.path, data)
        return 'multisine', text
    tones = ([{'amplitude_deg': args.amplitude_deg, 'frequency': args.frequency,
               'phase_deg': args.phase_deg}] if args.form == 'sine'
             else [_tone(t) for t in args.tone])
    document = {'components': tones, 'offset_deg': args.offset_deg}
    if args.ramp is not None:
        document['ramp'] = args.ramp
    if args.duration is not None:
        document['duration'] = args.duration
    return 'multisine', document


def run(args):
    """Publish the command and wait for the answer on NS/link_controller/status."""
    kind, payload = build_document(args)
    namespace = namespaces_from(args)[0]
    with tool_node('vts_send') as (node, executor):
        return _send(node, executor, kind, payload, namespace, args.timeout)


def _send(node, executor, kind, payload, namespace, timeout):
    answer = Future()
    status = node.create_subscription(
        String, topics.private(namespace, 'link_controller', 'status'),
        lambda msg: answer.done() or answer.set_result(msg.data), 10)
    qos = QoSProfile(depth=1)
    if kind == 'sampled':
        publisher = node.create_publisher(
            JointTrajectory, topics.resolve(namespace, topics.TRAJECTORY), qos)
        message = JointTrajectory(joint_names=['link'])
        for t, p in zip(payload['times_s'], payload['positions_deg']):
            message.points.append(JointTrajectoryPoint(
                positions=[math.radians(p)], time_from_start=duration_from_s(t)))
    else:
        publisher = node.create_publisher(
            String, topics.resolve(namespace, topics.MULTISINE), qos)
        message = String(data=payload if isinstance(payload, str) else json.dumps(payload))
    matched = Future()
    topic = publisher.topic_name

    def check_matched():
        # every known subscriber (the recorder too) matched, the controller among them,
        # and the answer's topic matched too: the answer of a controller that has not
        # matched this node yet is lost (seen in real time under SCHED_FIFO: the intake
        # matched first, the command was accepted, and vts send said "no answer")
        infos = node.get_subscriptions_info_by_topic(topic)
        if (any(i.node_name in LISTENERS and i.node_namespace == namespace for i in infos)
                and publisher.get_subscription_count() >= len(infos)
                and status.get_publisher_count() > 0 and not matched.done()):
            matched.set_result(True)
    node.create_timer(0.02, check_matched)
    if not spin_until(executor, matched, timeout):
        print(f'vts send: no link controller is listening in {namespace} '
              f'{where_else(node, "link_controller", namespace, timeout)}')
        return 1
    publisher.publish(message)
    if not spin_until(executor, answer, timeout):
        print(f'vts send: no answer within {timeout:g} s')
        return 1
    print(answer.result())
    return 0 if answer.result().startswith('accepted') else 3
