"""
The nodes' uniform ``main()``: a node asked to stop stops; one that cannot start says why.

A node asked to stop stops, its main thread stuck or not; a node that cannot start (unstable
gains) says why in one line and exits.
"""

import signal
import subprocess
import sys

import pytest
from ros_harness import next_domain_id
from vts_children import vts_env

#: a node run by ``run_node`` with a 1 s exit grace; STUCK=1 blocks its main thread for good
NODE = """
import os, sys, threading
from rclpy.node import Node
from vts_control.nodes.runner import run_node

class Probe(Node):
    def __init__(self):
        super().__init__('runner_probe')
        print('ready', flush=True)
        if os.environ['STUCK'] == '1':
            threading.Event().wait()          # a call that never returns to the spin

run_node(Probe, exit_grace=1.0)
"""


def run_and_stop(stuck, signum):
    """Start the probe node, send ``signum`` once it is up; return (status, stderr)."""
    env = {**vts_env(next_domain_id()), 'STUCK': '1' if stuck else '0'}
    child = subprocess.Popen([sys.executable, '-c', NODE], env=env, stdout=subprocess.PIPE,
                             stderr=subprocess.PIPE, text=True)
    try:
        assert child.stdout.readline().strip() == 'ready'   # blocks until the node is built
        child.send_signal(signum)                            # the process this test started
        _, stderr = child.communicate(timeout=30.0)
    finally:
        if child.poll() is None:
            child.kill()
            child.communicate()
    return child.returncode, stderr


@pytest.mark.parametrize('signum', [signal.SIGTERM, signal.SIGINT], ids=['SIGTERM', 'SIGINT'])
def test_a_node_whose_main_thread_is_stuck_is_ended_after_the_grace(signum):
    status, stderr = run_and_stop(True, signum)
    assert status == 1
    assert 'Probe: still running 1 s after the stop signal: exiting now' in stderr


def test_a_node_that_stops_cleanly_is_not_cut_short():
    status, stderr = run_and_stop(False, signal.SIGTERM)
    assert status == 0
    assert 'exiting now' not in stderr


def test_a_link_controller_started_with_unstable_gains_says_the_pole_and_exits():
    # as `ros2 run vts_control link_controller --ros-args -p ...` would (issue 12, bad input)
    env = vts_env(next_domain_id())
    child = subprocess.run(
        [sys.executable, '-m', 'vts_control.nodes.link_controller', '--ros-args', '-p',
         'gains.mode:=classic', '-p', 'gains.drive_bandwidth:=30.0'],
        env=env, capture_output=True, text=True, timeout=60.0)
    assert child.returncode != 0
    assert 'drive_bandwidth = 30.0' in child.stderr and '|z| = 1.0' in child.stderr, (
        child.stderr)
