"""What the consumers say of the publishers on a topic they take from one source."""

from vts_control.nodes.source import LEASE_S, publishers_line

USED = "only the source's states are used"


def test_a_second_publisher_is_named_with_which_one_is_used():
    assert publishers_line('joint_states', ['/rogue', '/vts/vts_sim_node'], USED) == (
        'more than one publisher on joint_states: /rogue, /vts/vts_sim_node; ' + USED)


def test_one_node_twice_is_said_to_be_a_restart_whose_dead_endpoint_dds_still_holds():
    # seen after a SIGKILL and vts up --restart: the killed process's writer lingers
    line = publishers_line('drive/command', ['/vts/link_controller'] * 2, 'first answer used')
    assert line == ('more than one publisher on drive/command: /vts/link_controller, '
                    '/vts/link_controller; first answer used (/vts/link_controller twice: a '
                    f'restarted node, whose killed process DDS forgets within {LEASE_S:g} s, '
                    'or two nodes of one name)')


def test_when_the_others_are_gone_it_says_so():
    assert publishers_line('bearing/command', [], USED) == 'one publisher on bearing/command again'
