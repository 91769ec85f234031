"""
The trajectory intake's worker process (real time): parses commands, publishes the echo.

Spawned once per link controller, on normal scheduling (:mod:`.trajectory_intake` says why
a process and not a thread). Besides the parse it publishes the latched restore echo of a
sampled trajectory (``~/accepted_trajectory``, up to ~480 kB) from a node of its own,
``<controller>_echo`` in the controller's namespace, and the echo never crosses back to the
controller: rclpy holds the GIL for the whole write of a publish (1.0 ms median, up to 3.5 ms
for 480 kB beside a 1 kHz loop, ``bench/intake_costs.py``), and in the controller's process
that GIL is the 1 kHz path's. What comes back of a parse is then the spline alone, with a
key in place of the echo; :func:`publish_echo` stamps the echo kept under it with the
start the controller chose and publishes it.
"""

from concurrent.futures import ProcessPoolExecutor
from dataclasses import replace
import itertools
import multiprocessing

from rclpy.qos import DurabilityPolicy, QoSProfile
from trajectory_msgs.msg import JointTrajectory
from vts_control.nodes.command_bytes import parse_trajectory_bytes, stamped
from vts_control.nodes.scheduling import normal_scheduling

LATCHED = QoSProfile(depth=1, durability=DurabilityPolicy.TRANSIENT_LOCAL)
KEPT_ECHOES = 4          # echoes of parsed commands not (yet) applied, kept at most
_worker = {}             # this worker process's state (empty in the controller's process)
_keys = itertools.count(1)


def start_worker(echo_topic, domain_id, namespace, name):
    """
    Create the pool and spawn its process (on the thread that calls this).

    ``echo_topic``: the resolved name of ``~/accepted_trajectory``; ``domain_id``, the
    controller's; ``namespace`` and ``name`` name the echo node after the controller.
    """
    pool = ProcessPoolExecutor(1, multiprocessing.get_context('spawn'), initializer=_init,
                               initargs=(echo_topic, domain_id, namespace, name))
    pool.submit(int)                   # the process is spawned at the first task
    return pool


def _init(echo_topic, domain_id, namespace, name):
    normal_scheduling()
    _worker.update(topic=echo_topic, domain_id=domain_id, namespace=namespace,
                   name=f'{name}_echo', echoes={}, publisher=None)


def parse_trajectory_keeping_echo(data, limits):
    """Parse like :func:`parse_trajectory_bytes`; keep the echo here, return its key."""
    command, what = parse_trajectory_bytes(data, limits)
    key, echoes = next(_keys), _worker['echoes']
    echoes[key] = command.echo
    while len(echoes) > KEPT_ECHOES:
        echoes.pop(next(iter(echoes)))
    return replace(command, echo=key), what


def publish_echo(echo, start):
    """
    Publish the echo (kept under the key ``echo``, or bytes) stamped with ``start``.

    Return whether there was one to publish (a key is used once).
    """
    data = echo if isinstance(echo, bytes) else _worker['echoes'].pop(echo, None)
    if data is None:
        return False
    _publisher().publish(stamped(data, start))
    return True


def _publisher():
    """Return the echo publisher, made at the first echo (no DDS participant before)."""
    if _worker['publisher'] is None:
        import rclpy
        from vts_control.nodes.transport import enlarge_receive_buffers, use_udp_user_data
        use_udp_user_data()
        context = rclpy.Context()
        rclpy.init(context=context, domain_id=_worker['domain_id'])
        node = rclpy.create_node(_worker['name'], namespace=_worker['namespace'],
                                 context=context, start_parameter_services=False)
        enlarge_receive_buffers(node.get_logger().warning)     # the graph's discovery burst
        _worker['publisher'] = node.create_publisher(JointTrajectory, _worker['topic'],
                                                     LATCHED)
    return _worker['publisher']
