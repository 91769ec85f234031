"""
Fast DDS with the user data on UDP loopback: a 1 kHz publish never waits for a port check.

Under ``ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST`` a participant of rmw_fastrtps (Jazzy) has
shared memory beside UDP on loopback by default. A writer that first sends to the
shared-memory port of a newly joined reader runs the port's health check inside that send,
and waits for the reader's listener to wake: up to a third of the check's 1 s timeout.
Measured: 134-334 ms stalls of the states' or the commands' publish, each a watchdog trip,
when ``vts record``, a bench probe or the tone estimator joined (eProsima/Fast-DDS#6535).
The profile :data:`PROFILE` makes a participant announce only a UDP locator on 127.0.0.1
for its user data, so no writer opens a shared-memory port of it, and gives it one
transport, UDP on the loopback interface: its sockets listen on 127.0.0.1, not on every
address of the machine. Discovery is left as the discovery range sets it.

On UDP a big message comes as a burst of 64 kB datagrams: a 10,000-point trajectory and a
1 MB document sent together dropped 4 datagrams at the link controller's socket and 9 at
``vts up``'s, at the kernel's default receive buffer (208 kB; ``/proc/net/udp`` counts them
per socket), and a reliable reader that loses a state's datagram gets it only once the
writer repairs it, its command late. A participant's ``listenSocketBufferSize`` in the
profile left every socket at the kernel's default, so :func:`enlarge_receive_buffers` asks
the kernel for :data:`RECEIVE_BUFFER` on each UDP socket of the process once its participant
exists (``net.core.rmem_max`` caps it); a profile of the user's own gets the same. (Found
later: the transport descriptor's own ``receiveBufferSize`` in :data:`PROFILE` does give the
listening sockets the size, capped silently at ``rmem_max``; see docs/STATUS.md.)
"""

import os
import socket
import stat

PROFILE = os.path.join(os.path.dirname(os.path.abspath(__file__)), 'fastdds_udp_user_data.xml')
#: the variables Fast DDS 2 and 3 read a default profile file from
PROFILE_VARIABLES = ('FASTRTPS_DEFAULT_PROFILES_FILE', 'FASTDDS_DEFAULT_PROFILES_FILE')
#: bytes of receive buffer asked for each UDP socket (a 1 MB document and more fit)
RECEIVE_BUFFER = 4 << 20


def ensure_localhost_discovery(environ=os.environ):
    """Keep DDS discovery on loopback unless the user chose a range (README: The two commands)."""
    environ.setdefault('ROS_AUTOMATIC_DISCOVERY_RANGE', 'LOCALHOST')


def use_udp_user_data(environ=os.environ):
    """
    Make :data:`PROFILE` the Fast DDS default profile unless the user has one of their own.

    Call it before the first context is initialised; the processes started afterwards inherit
    it. Returns the profile file now in force (the user's, or :data:`PROFILE`).
    """
    for variable in PROFILE_VARIABLES:
        if environ.get(variable):
            return environ[variable]
    environ['FASTRTPS_DEFAULT_PROFILES_FILE'] = PROFILE
    return PROFILE


def enlarge_receive_buffers(warn, size=RECEIVE_BUFFER):
    """
    Ask for ``size`` bytes of receive buffer on every UDP socket of this process.

    Call it once the process's DDS participant exists (after its first node is created).
    Returns the sizes the kernel granted (bytes, as ``SO_RCVBUF`` counts them: ``size`` or
    ``net.core.rmem_max``, whichever is smaller); an empty list where there is no ``/proc``.
    ``warn(line)`` hears once if a socket got less.
    """
    granted = []
    try:
        descriptors = os.listdir('/proc/self/fd')
    except OSError:
        return granted
    for name in descriptors:
        try:
            if not stat.S_ISSOCK(os.fstat(int(name)).st_mode):
                continue
            duplicate = os.dup(int(name))                # shares the socket; closed below
        except OSError:
            continue                                    # closed meanwhile, or not ours to see
        try:
            sock = socket.socket(fileno=duplicate)
        except OSError:
            os.close(duplicate)
            continue
        with sock:
            if sock.type != socket.SOCK_DGRAM or sock.family not in (socket.AF_INET,
                                                                     socket.AF_INET6):
                continue
            try:
                sock.setsockopt(socket.SOL_SOCKET, socket.SO_RCVBUF, size)
                granted.append(sock.getsockopt(socket.SOL_SOCKET, socket.SO_RCVBUF) // 2)
            except OSError:
                continue
    if granted and min(granted) < size:
        warn(f'UDP receive buffers: {min(granted) // 1024} kB granted of {size // 1024} kB '
             f'asked (net.core.rmem_max caps it): a burst of big messages may delay a state '
             f'(docs/realtime.md#transports)')
    return granted
