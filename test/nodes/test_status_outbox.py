"""The status outbox: lines and posted jobs go out in order, off the caller's thread."""

import threading

from rcl_interfaces.msg import Log
import rclpy
from std_msgs.msg import String

from vts_control.nodes.fast_path import FastPath
from vts_control.nodes.rosout import ROSOUT_QOS
from vts_control.nodes.status_outbox import StatusOutbox


def _run(ros, inline):
    node = ros.add(lambda **kw: rclpy.create_node('talker', **kw))
    status = ros.probe(String, '/vts/talker/status')
    outbox = StatusOutbox(node)
    assert ros.wait_for_graph(lambda: outbox.publisher.get_subscription_count() > 0)
    outbox.set_inline(inline)
    threads = []

    def job():
        threads.append(threading.current_thread())
        outbox.publisher.publish(String(data='job'))
    try:
        outbox.put('info', 'one')
        outbox.post(job)
        outbox.put('info', 'two')
        assert outbox.flush()
        assert status.wait_count(3)
    finally:
        outbox.close()
    return [m.data for m in status.messages], threads


def test_a_posted_job_runs_in_order_with_the_lines_on_the_outbox_thread(ros):
    lines, threads = _run(ros, inline=False)
    assert lines == ['one', 'job', 'two']
    assert threads and threads[0] is not threading.current_thread()


def test_in_lockstep_a_posted_job_runs_in_the_callers_thread(ros):
    lines, threads = _run(ros, inline=True)
    assert lines == ['one', 'job', 'two']
    assert threads == [threading.current_thread()]


def test_lines_reach_the_log_with_their_severity(ros, capfd):
    node = ros.add(lambda **kw: rclpy.create_node('talker', **kw))
    outbox = StatusOutbox(node)
    try:
        outbox.put('info', 'hello there')
        outbox.put('warn', 'careful: 7 > 5')
        outbox.put('warn', 'careful again')         # within THROTTLE_S: on ~/status only
        assert outbox.flush()
    finally:
        outbox.close()
    log = capfd.readouterr().err
    assert '[INFO]' in log and '[vts.talker]: hello there' in log, log
    assert '[WARN]' in log and '[vts.talker]: careful: 7 > 5' in log, log
    assert 'careful again' not in log, log


def test_a_failing_job_is_said_and_the_lines_after_it_still_go_out(ros, capfd):
    node = ros.add(lambda **kw: rclpy.create_node('talker', **kw))
    status = ros.probe(String, '/vts/talker/status')
    outbox = StatusOutbox(node)
    assert ros.wait_for_graph(lambda: outbox.publisher.get_subscription_count() > 0)
    try:
        outbox.post(lambda: 1 / 0)
        outbox.put('info', 'still here')
        assert outbox.flush() and status.wait_count(1)
    finally:
        outbox.close()
    assert [m.data for m in status.messages] == ['still here']
    assert 'a job failed: ZeroDivisionError' in capfd.readouterr().err


def test_a_line_that_fails_to_publish_is_said_and_the_thread_goes_on(ros, capfd):
    # the thread returned on the first exception: every later line and job stayed queued
    node = ros.add(lambda **kw: rclpy.create_node('talker', **kw))
    status = ros.probe(String, '/vts/talker/status')
    outbox = StatusOutbox(node)
    assert ros.wait_for_graph(lambda: outbox.publisher.get_subscription_count() > 0)
    publisher, failed = outbox.publisher, []

    class Once:                           # a publisher whose first write fails
        def publish(self, msg):
            if not failed:
                failed.append(msg.data)
                raise ValueError('injected')
            publisher.publish(msg)
    outbox.publisher = Once()
    try:
        outbox.put('info', 'lost')
        outbox.put('info', 'still here')
        assert outbox.flush() and status.wait_count(1)
    finally:
        outbox.close()
    assert failed == ['lost'] and [m.data for m in status.messages] == ['still here']
    assert "a line was lost: ValueError('injected')" in capfd.readouterr().err


def test_on_a_composed_real_time_graph_the_lines_reach_rosout_by_the_dds_outbox(ros):
    node = ros.add(lambda **kw: rclpy.create_node('talker', enable_rosout=False, **kw))
    path = FastPath.enable(node.context, [])
    rosout = ros.probe(Log, '/rosout', ROSOUT_QOS)
    outbox = StatusOutbox(node)
    try:
        assert outbox.rosout is not None
        assert ros.wait_for_graph(lambda: outbox.rosout.publisher.get_subscription_count() > 0)
        outbox.put('info', 'one')
        outbox.put('error', 'bad')
        assert outbox.flush()
        assert rosout.wait_for(lambda lines: len([m for m in lines
                                                  if m.name == 'vts.talker']) >= 2)
        lines = [(m.level, m.msg, m.function) for m in rosout.messages
                 if m.name == 'vts.talker']
        assert lines == [(Log.INFO, 'one', 'log'), (Log.ERROR, 'bad', 'log')]
        assert path.outbox.close()          # drained: every write counted
        assert path.outbox.written == 4     # two ~/status lines, two /rosout lines
    finally:
        outbox.close()
        FastPath.disable(node.context)
