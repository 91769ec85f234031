"""``vts adapt on|off``: the enable service from the venv, through real ROS."""

from vts_children import vts_beside, vts_run

from vts_control.nodes.stiffness_controller import StiffnessControllerNode


def adapt(ros, node, *args):
    """Run ``vts adapt ARGS`` while the graph spins; return (status, output)."""
    status, out, err = vts_beside(ros.executor, node, ros.domain_id, 'adapt', *args)
    return status, out + err


def test_adapt_on_and_off_set_the_enabled_parameter(ros):
    node = ros.add(StiffnessControllerNode)
    assert node.get_parameter('enabled').value is False
    status, output = adapt(ros, node, 'on')
    assert (status, output) == (0, '/vts: adapting\n')
    assert node.get_parameter('enabled').value is True
    status, output = adapt(ros, node, 'off')
    assert status == 0 and output.startswith('/vts: holding'), output
    assert node.get_parameter('enabled').value is False


def test_adapt_in_a_namespace_without_a_controller_names_where_one_runs(ros):
    node = ros.add(StiffnessControllerNode)
    status, output = adapt(ros, node, 'on', '--namespace', '/nobody', '--timeout', '3')
    assert status == 1
    assert output == ('vts adapt: /nobody/stiffness_controller/enable is not available '
                      '(stiffness_controller runs in /vts)\n')
    assert node.get_parameter('enabled').value is False


def test_adapt_refuses_a_state_it_does_not_know():
    result = vts_run('adapt', 'maybe', timeout=60)
    assert result.returncode == 2
    assert "invalid choice: 'maybe'" in result.stderr and result.stderr.count('\n') == 1
