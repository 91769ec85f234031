"""``vts send`` and ``vts calibrate``'s ``--namespace``: the actuator named, through real ROS."""

import argparse
import subprocess

from rclpy.task import Future
from vts_children import vts_child, vts_env

from vts_control.bringup.composed import ComposedGraph
from vts_control.cli.up_tool import add_namespace_arguments, namespaces_from
from vts_control.nodes.runner import spin_until


def _namespaces(several, *argv):
    parser = argparse.ArgumentParser()
    add_namespace_arguments(parser, several=several)
    return namespaces_from(parser.parse_args(argv))


def test_one_namespace_is_taken_whole_and_several_each():
    assert _namespaces(False, '--namespace', '/arm') == ('/arm',)
    assert _namespaces(False) == ('/vts',)
    assert _namespaces(True, '--namespace', '/arm', '--namespace', 'leg') == ('/arm', '/leg')
    assert _namespaces(True, '--actuators', 'a,b') == ('/a', '/b')


def test_send_reaches_the_link_controller_of_the_namespace_it_names(ros):
    graph = ComposedGraph(lockstep=True, context=ros.context, namespaces=('/arm',))
    try:
        assert graph.connect(timeout=10.0) == []
        sent = vts_child('send', '--namespace', '/arm', 'sine', '--amplitude-deg', '3',
                         '--frequency', '1.6', env=vts_env(ros.domain_id),
                         stderr=subprocess.PIPE)
        done = Future()
        timer = graph.nodes['link_controller'].create_timer(
            0.05, lambda: sent.poll() is not None and not done.done() and done.set_result(1))
        assert spin_until(graph.executor, done, 60.0)
        timer.destroy()
        out, err = sent.communicate(timeout=10.0)
    finally:
        graph.close()
    assert sent.returncode == 0 and out.startswith('accepted'), out + err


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
