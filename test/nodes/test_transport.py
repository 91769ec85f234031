"""The Fast DDS profile every vts_control process uses, and its UDP receive buffers."""

import os
import re
import shutil
import signal
import socket
import subprocess
import sys
import xml.etree.ElementTree as ElementTree

import rclpy
from ros_harness import next_domain_id

from vts_control.nodes.transport import (
    enlarge_receive_buffers, ensure_localhost_discovery, PROFILE, RECEIVE_BUFFER,
    use_udp_user_data)

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
NS = '{http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles}'


def test_the_profile_announces_user_data_on_loopback_udp_only():
    root = ElementTree.parse(PROFILE).getroot()
    participant = root.find(f'{NS}participant')
    assert participant.get('is_default_profile') == 'true'
    locators = participant.findall(f'{NS}rtps/{NS}defaultUnicastLocatorList/{NS}locator')
    assert [[(kind.tag, kind.find(f'{NS}address').text) for kind in locator]
            for locator in locators] == [[(f'{NS}udpv4', '127.0.0.1')]]
    # one transport, UDP listening on the loopback interface only
    assert participant.find(f'{NS}rtps/{NS}useBuiltinTransports').text == 'false'
    used = [t.text for t in participant.findall(f'{NS}rtps/{NS}userTransports/{NS}transport_id')]
    descriptors = {d.find(f'{NS}transport_id').text: d
                   for d in root.findall(f'{NS}transport_descriptors/{NS}transport_descriptor')}
    assert [descriptors[t].find(f'{NS}type').text for t in used] == ['UDPv4']
    assert [a.text for a in descriptors[used[0]].findall(
        f'{NS}interfaceWhiteList/{NS}address')] == ['127.0.0.1']


def test_discovery_stays_on_loopback_unless_the_user_chose_a_range():
    # what vts's main and run_node (every node's main) call before their first context
    environ = {}
    ensure_localhost_discovery(environ)
    assert environ == {'ROS_AUTOMATIC_DISCOVERY_RANGE': 'LOCALHOST'}
    environ = {'ROS_AUTOMATIC_DISCOVERY_RANGE': 'SUBNET'}
    ensure_localhost_discovery(environ)
    assert environ == {'ROS_AUTOMATIC_DISCOVERY_RANGE': 'SUBNET'}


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


def _rmem_max():
    with open('/proc/sys/net/core/rmem_max') as f:
        return int(f.read())


def _udp_sockets(pid):
    """Return (local address, port, receive buffer in bytes) of ``pid``'s UDP sockets."""
    lines = subprocess.run([shutil.which('ss') or 'ss', '-uampn'], capture_output=True,
                           text=True, check=True).stdout.splitlines()
    sockets = []
    for line, after in zip(lines, lines[1:]):
        if f'pid={pid},' in line:
            address, port = line.split()[3].rsplit(':', 1)
            sockets.append((address, int(port), int(re.search(r'rb(\d+)', after).group(1)) // 2))
    return sockets


def _udp_receive_buffers(pid):
    """Return the receive buffers (bytes, as SO_RCVBUF counts) of ``pid``'s UDP sockets."""
    return [size for _, _, size in _udp_sockets(pid)]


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
        sockets = _udp_sockets(node.pid)
    finally:
        node.send_signal(signal.SIGINT)
        node.communicate(timeout=30.0)
    # every port Fast DDS listens on (a dds.udp.<port> thread each) is bound to loopback
    listening = {int(name.split('.')[-1]) for name in threads if name.startswith('dds.udp.')}
    assert len(listening) >= 2, threads
    assert {port: address for address, port, _ in sockets if port in listening} == \
        dict.fromkeys(listening, '127.0.0.1'), sockets
    # a burst of big messages fits its sockets (the kernel's default, 208 kB, dropped some)
    buffers = [size for _, _, size in sockets]
    assert len(buffers) >= 3, buffers
    assert min(buffers) >= min(RECEIVE_BUFFER, _rmem_max()), buffers
    # Fast DDS's shared-memory watchdog runs, but no port listens on shared memory
    assert 'dds.shm.wdog' in threads, threads
    assert [name for name in threads if name.startswith('dds.shm.') and name != 'dds.shm.wdog'] \
        == [], threads
    assert any(name.startswith('dds.udp.') for name in threads), threads


def test_receive_buffers_are_asked_on_every_udp_socket_of_the_participant():
    context = rclpy.Context()
    rclpy.init(context=context, domain_id=next_domain_id())
    try:
        node = rclpy.create_node('buffers', context=context)
        before = _udp_receive_buffers(os.getpid())
        warnings = []
        granted = enlarge_receive_buffers(warnings.append)
        after = _udp_receive_buffers(os.getpid())
        node.destroy_node()
    finally:
        rclpy.shutdown(context=context)
    expected = min(RECEIVE_BUFFER, _rmem_max())
    # every socket ss shows for this process (the participant's, and any other UDP one)
    assert len(before) >= 3 and len(after) == len(before) and len(granted) >= len(after)
    assert min(after) >= expected and granted == [expected] * len(granted), (after, granted)
    assert warnings == ([] if expected == RECEIVE_BUFFER else warnings[:1]), warnings


def test_a_capped_buffer_is_said_once_with_the_limit():
    with socket.socket(socket.AF_INET, socket.SOCK_DGRAM), \
            socket.socket(socket.AF_INET, socket.SOCK_DGRAM):
        warnings = []
        enlarge_receive_buffers(warnings.append, size=2 * _rmem_max())
    assert len(warnings) == 1 and 'net.core.rmem_max' in warnings[0], warnings
    assert f'{_rmem_max() // 1024} kB granted of {2 * _rmem_max() // 1024} kB' in warnings[0]
