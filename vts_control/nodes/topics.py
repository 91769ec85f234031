"""
The topic names of one actuator, relative (REP 135): the namespace is pushed from outside.

Every node of an actuator uses these relative names, so a node started under a namespace
(``--ros-args -r __ns:=/a``, or ``vts up --namespace /a``) talks only to its own actuator.
``/clock`` and ``/diagnostics`` stay global. The bring-up and the tools default to the
namespace :data:`DEFAULT_NAMESPACE`, which gives the topics users know (``/vts/joint_states``,
``/vts/drive/command``, ...).
"""

import re

DEFAULT_NAMESPACE = '/vts'

JOINT_STATES = 'joint_states'
DRIVE_COMMAND = 'drive/command'
BEARING_COMMAND = 'bearing/command'
MOTOR_STATE = 'motor_state'
GROUND_TRUTH = 'ground_truth'
LINK_REFERENCE = 'link_reference'
LINK_PLAN = 'link_plan'
LINK_PLAN_TONES = 'link_plan/tones'
TRAJECTORY = 'trajectory'
MULTISINE = 'trajectory/multisine'
DOMINANT_TONE = 'dominant_tone'
STIFFNESS_STATE = 'stiffness/state'
LOCKSTEP_READY = 'lockstep/ready'
CLOCK = '/clock'
DIAGNOSTICS = '/diagnostics'

_NAME_PART = re.compile(r'[A-Za-z_][A-Za-z0-9_]*')

#: the command topic of each actuator axis
AXIS_COMMANDS = {'drive': DRIVE_COMMAND, 'bearing': BEARING_COMMAND}

#: samples the simulator's output writers and the recorder's readers keep: 5 s of 1 kHz
#: states, so a recorder stopped for seconds (a host that stops the VM, a disk flush) is
#: resent what it missed; with 1 s, a recorder stopped 2.5 s lost 464 states in a row
RECORDED_DEPTH = 5000


def normalize_namespace(namespace):
    """Return ``namespace`` as ROS writes it: a leading ``/``, no trailing one (``/`` alone)."""
    text = '/' + str(namespace).strip().strip('/')
    for part in text.split('/')[1:]:
        if part and not _NAME_PART.fullmatch(part):
            raise ValueError(f'namespace {namespace!r} is not a valid ROS namespace: {part!r} '
                             f'must be letters, digits and _, not starting with a digit')
    return text


def resolve(namespace, name):
    """Return the fully qualified name of the relative topic ``name`` in ``namespace``."""
    if name.startswith('/'):
        return name
    namespace = normalize_namespace(namespace)
    return f'{namespace.rstrip("/")}/{name}'


def private(namespace, node_name, name):
    """Return the fully qualified name of a node's private topic or service (``~/name``)."""
    return resolve(namespace, f'{node_name}/{name}')
