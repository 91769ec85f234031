"""``vts send``'s ``--namespace`` and ``--timeout``, and the namespaces every tool parses."""

import argparse
import re

import pytest
from vts_children import vts_beside

from vts_control.bringup.composed import ComposedGraph
from vts_control.cli.common import UsageError
from vts_control.cli.up_tool import add_namespace_arguments, namespaces_from


def _namespaces(several, *argv):
    parser = argparse.ArgumentParser()
    add_namespace_arguments(parser, several=several)
    return namespaces_from(parser.parse_args(argv))


def test_one_namespace_is_taken_whole_and_several_each():
    assert _namespaces(False, '--namespace', '/arm') == ('/arm',)
    assert _namespaces(False) == ('/vts',)
    assert _namespaces(True, '--namespace', '/arm', '--namespace', 'leg') == ('/arm', '/leg')
    assert _namespaces(True, '--actuators', 'a,b') == ('/a', '/b')


@pytest.mark.parametrize('several, given', [(False, ''), (True, ''), (True, ' ')])
def test_an_empty_namespace_is_refused_naming_it(several, given):
    with pytest.raises(UsageError, match=re.escape(f'--namespace {given!r}: give a namespace')):
        _namespaces(several, '--namespace', given)


@pytest.mark.parametrize('given', ['', 'a,,b', 'a,', ' '])
def test_an_empty_actuator_name_is_refused_naming_the_list(given):
    expected = f'--actuators {given!r}: each name between the commas must be given'
    with pytest.raises(UsageError, match=re.escape(expected)):
        _namespaces(True, '--actuators', given)


def _finished(graph, *args):
    """Run ``vts send ARGS`` while ``graph`` spins; return (status, stdout, stderr)."""
    return vts_beside(graph.executor, graph.nodes['link_controller'],
                      graph.context.get_domain_id(), 'send', *args)


def test_send_reaches_the_link_controller_of_the_namespace_it_names(ros):
    graph = ComposedGraph(lockstep=True, context=ros.context, namespaces=('/arm',))
    try:
        assert graph.connect(timeout=10.0) == []
        status, out, err = _finished(graph, '--namespace', '/arm', 'sine', '--amplitude-deg',
                                     '3', '--frequency', '1.6')
        assert status == 0 and out.startswith('accepted'), out + err
        # a namespace with no actuator: the refusal names where the link controller runs
        wrong = _finished(graph, '--namespace', '/nope', '--timeout', '3', 'stop')
    finally:
        graph.close()
    assert wrong[:2] == (1, 'vts send: no link controller is listening in /nope '
                            '(link_controller runs in /arm)\n'), wrong


def _send_args(*argv):
    from vts_control.cli.main import build_parser
    args = build_parser().parse_args(['send', *argv])
    return namespaces_from(args)[0], args.timeout


def test_namespace_and_timeout_are_taken_before_the_form_or_after_it():
    assert _send_args('stop') == ('/vts', 10.0)
    assert _send_args('--namespace', '/a', '--timeout', '3', 'stop') == ('/a', 3.0)
    assert _send_args('stop', '--namespace', '/a', '--timeout', '3') == ('/a', 3.0)
    assert _send_args('--namespace', '/a', 'sine', '--amplitude-deg', '1', '--frequency', '1',
                      '--timeout', '2') == ('/a', 2.0)
