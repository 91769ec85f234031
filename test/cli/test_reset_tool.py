"""``vts reset``: the controllers' ``~/reset`` from the venv, through real ROS."""

from vts_children import vts_beside, vts_run

from vts_control.nodes.link_controller import LinkControllerNode
from vts_control.nodes.stiffness_controller import StiffnessControllerNode


def reset(ros, node, *args):
    """Run ``vts reset ARGS`` while the graph spins; return (status, output)."""
    status, out, err = vts_beside(ros.executor, node, ros.domain_id, 'reset', *args)
    return status, out + err


def test_reset_leaves_a_link_fault_and_says_what_each_controller_answered(ros):
    link = ros.add(LinkControllerNode)
    ros.add(StiffnessControllerNode)
    link.supervisor.judge(1.0, 1.2, 0.0, 0.0)       # 69 deg: past the 62 deg limit
    assert link.supervisor.mode == 'fault'
    status, output = reset(ros, link)
    assert (status, output) == (0, '/vts/link_controller: fault cleared: holding the measured '
                                   'motion; send a new command\n/vts/stiffness_controller: not '
                                   'in fault\n')
    assert link.supervisor.mode == 'hold'
    status, output = reset(ros, link, 'link')       # nothing left to leave: said, no error
    assert (status, output) == (0, '/vts/link_controller: not in fault (mode hold)\n')


def test_reset_without_a_graph_says_so_in_one_line(ros):
    node = ros.add(StiffnessControllerNode)
    status, output = reset(ros, node, 'link', '--namespace', '/nobody', '--timeout', '1')
    assert (status, output) == (1, 'vts reset: /nobody/link_controller/reset is not available '
                                   '(is the graph up?)\n')


def test_reset_refuses_a_controller_it_does_not_know():
    result = vts_run('reset', 'drive', timeout=60)
    assert result.returncode == 2
    assert "invalid choice: 'drive'" in result.stderr and result.stderr.count('\n') == 1
