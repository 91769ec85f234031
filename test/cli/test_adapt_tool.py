"""``vts adapt on|off``: the enable service from the venv, through real ROS."""

import os
import subprocess
import sys

from vts_control.nodes.stiffness_controller import StiffnessControllerNode

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))


def adapt(ros, node, *args):
    """Run ``vts adapt ARGS`` on the test's domain while the graph spins; return it."""
    env = {**os.environ, 'PYTHONPATH': ROOT, 'ROS_DOMAIN_ID': str(ros.domain_id)}
    child = subprocess.Popen([sys.executable, '-m', 'vts_control.cli.main', 'adapt', *args],
                             env=env, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    timer = node.create_timer(0.05, ros.check_waits)     # looks at the child while spinning
    try:
        assert ros.wait_until(lambda: child.poll() is not None, timeout=60.0)
    finally:
        node.destroy_timer(timer)
    out, err = child.communicate(timeout=10.0)
    return child.returncode, out + err


def test_adapt_on_and_off_set_the_enabled_parameter(ros):
    node = ros.add(StiffnessControllerNode)
    assert node.get_parameter('enabled').value is False
    status, output = adapt(ros, node, 'on')
    assert (status, output) == (0, '/vts: adapting\n')
    assert node.get_parameter('enabled').value is True
    status, output = adapt(ros, node, 'off')
    assert status == 0 and output.startswith('/vts: holding'), output
    assert node.get_parameter('enabled').value is False


def test_adapt_without_a_graph_says_so_in_one_line(ros):
    node = ros.add(StiffnessControllerNode)
    status, output = adapt(ros, node, 'on', '--namespace', '/nobody', '--timeout', '1')
    assert status == 1
    assert output == ('vts adapt: /nobody/stiffness_controller/enable is not available '
                      '(is the graph up?)\n')
    assert node.get_parameter('enabled').value is False


def test_adapt_refuses_a_state_it_does_not_know():
    result = subprocess.run([sys.executable, '-m', 'vts_control.cli.main', 'adapt', 'maybe'],
                            env={**os.environ, 'PYTHONPATH': ROOT}, capture_output=True,
                            text=True, timeout=60)
    assert result.returncode == 2
    assert "invalid choice: 'maybe'" in result.stderr and result.stderr.count('\n') == 1
