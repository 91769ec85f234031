"""The Fast DDS profile every vts_control process uses: user data on UDP loopback."""

import os
import signal
import subprocess
import sys
import xml.etree.ElementTree as ElementTree

from ros_harness import next_domain_id

from vts_control.nodes.transport import PROFILE, use_udp_user_data

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
NS = '{http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles}'


def test_the_profile_announces_user_data_on_loopback_udp_only():
    root = ElementTree.parse(PROFILE).getroot()
    participant = root.find(f'{NS}participant')
    assert participant.get('is_default_profile') == 'true'
    locators = participant.findall(f'{NS}rtps/{NS}defaultUnicastLocatorList/{NS}locator')
    assert [[(kind.tag, kind.find(f'{NS}address').text) for kind in locator]
            for locator in locators] == [[(f'{NS}udpv4', '127.0.0.1')]]


def test_a_profile_of_the_users_own_takes_precedence():
    for variable in ('FASTRTPS_DEFAULT_PROFILES_FILE', 'FASTDDS_DEFAULT_PROFILES_FILE'):
        environ = {variable: '/home/me/mine.xml'}
        assert use_udp_user_data(environ) == '/home/me/mine.xml'
        assert environ == {variable: '/home/me/mine.xml'}
    environ = {'FASTRTPS_DEFAULT_PROFILES_FILE': ''}
    assert use_udp_user_data(environ) == PROFILE
    assert environ == {'FASTRTPS_DEFAULT_PROFILES_FILE': PROFILE}


def _dds_threads(pid):
    names = []
    for tid in os.listdir(f'/proc/{pid}/task'):
        with open(f'/proc/{pid}/task/{tid}/comm') as f:
            names.append(f.read().strip())
    return sorted(name for name in names if name.startswith('dds.'))


def test_a_node_process_listens_for_user_data_on_udp_and_not_on_shared_memory():
    # as `ros2 run vts_control vts_sim_node` starts it, without any profile of the user's
    env = {k: v for k, v in os.environ.items() if not k.endswith('_DEFAULT_PROFILES_FILE')}
    env.update({'ROS_DOMAIN_ID': str(next_domain_id()), 'PYTHONPATH': ROOT})
    node = subprocess.Popen([sys.executable, '-m', 'vts_sim_node.node'],
                            env=env, stdout=subprocess.PIPE, stderr=subprocess.STDOUT,
                            text=True)
    try:
        assert 'vts_sim_node' in node.stdout.readline()     # the node is up, and says so
        threads = _dds_threads(node.pid)
    finally:
        node.send_signal(signal.SIGINT)
        node.communicate(timeout=30.0)
    # the shared-memory transport is there (rmw_fastrtps adds it), but no port listens on it
    assert 'dds.shm.wdog' in threads, threads
    assert [name for name in threads if name.startswith('dds.shm.') and name != 'dds.shm.wdog'] \
        == [], threads
    assert any(name.startswith('dds.udp.') for name in threads), threads
