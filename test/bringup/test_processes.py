"""The multi-process bring-up's pure parts: the environment of the node processes."""

from vts_control.bringup.processes import node_environment, NODE_TRANSPORTS


def test_node_processes_use_udp_unless_the_user_chose_the_transports():
    # shared memory can stall a publisher 333 ms in the port health check (processes.py)
    environ = {'ROS_DOMAIN_ID': '7'}
    assert node_environment(environ) == {'ROS_DOMAIN_ID': '7',
                                         'FASTDDS_BUILTIN_TRANSPORTS': NODE_TRANSPORTS}
    assert NODE_TRANSPORTS == 'UDPv4'
    chosen = {'FASTDDS_BUILTIN_TRANSPORTS': 'SHM'}
    assert node_environment(chosen) == chosen
    assert environ == {'ROS_DOMAIN_ID': '7'}            # the caller's mapping is not changed
