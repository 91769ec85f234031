"""``vts adapt on|off``: the enable service from the venv, through real ROS."""

import subprocess

from vts_children import vts_child, vts_env, vts_run

from vts_control.nodes.stiffness_controller import StiffnessControllerNode


def adapt(ros, node, *args):
    """Run ``vts adapt ARGS`` on the test's domain while the graph spins; return it."""
    child = vts_child('adapt', *args, env=vts_env(ros.domain_id), stderr=subprocess.PIPE)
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
    result = vts_run('adapt', 'maybe', timeout=60)
    assert result.returncode == 2
    assert "invalid choice: 'maybe'" in result.stderr and result.stderr.count('\n') == 1
