"""
Fast DDS with the user data on UDP loopback: a 1 kHz publish never waits for a port check.

Under ``ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST`` rmw_fastrtps (Jazzy) gives every participant
the shared-memory transport beside UDP on loopback, whatever an XML profile says about
transports. A writer that first sends to the shared-memory port of a newly joined reader runs
the port's health check inside that send, and waits for the reader's listener to wake: up to a
third of the check's 1 s timeout. Measured: 134-334 ms stalls of the states' or the commands'
publish, each a watchdog trip, when ``vts record``, a bench probe or the tone estimator joined
(eProsima/Fast-DDS#6535). The profile :data:`PROFILE` makes a participant announce only a UDP
locator on 127.0.0.1 for its user data, so no writer opens a shared-memory port of it.
Discovery is left as the discovery range sets it.
"""

import os

PROFILE = os.path.join(os.path.dirname(os.path.abspath(__file__)), 'fastdds_udp_user_data.xml')
#: the variables Fast DDS 2 and 3 read a default profile file from
PROFILE_VARIABLES = ('FASTRTPS_DEFAULT_PROFILES_FILE', 'FASTDDS_DEFAULT_PROFILES_FILE')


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
