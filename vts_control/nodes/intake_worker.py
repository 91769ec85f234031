"""
The link controller's command intake in real time: a process that takes, parses and echoes.

Spawned once per link controller at its first state in real time, on normal scheduling
(:mod:`.trajectory_intake` says why a process and not a thread). It has a node of its own,
``<controller>_intake`` in the controller's namespace, which:

- subscribes to the two command topics, so that a big message never enters the controller's
  process: there, taking a 1 MB document off DDS kept the 1 kHz executor thread from the
  next state, and the commands came up to 1.5 ms later (processes mode, measured), whatever
  was done with the bytes after;
- checks each message's size, deserializes, validates and builds its spline
  (:mod:`.command_bytes`), and sends the controller the command, or the rejection and why,
  over a pipe, in pieces (:func:`send_pieces`); a sampled trajectory's restore echo stays
  here, under a key;
- publishes that echo (``~/accepted_trajectory``, latched, up to ~480 kB) once the
  controller says the start (:func:`publish_echo`): rclpy holds the GIL for the whole write
  of a publish (1.0 ms median, up to 3.5 ms beside a 1 kHz loop, ``bench/intake_costs.py``).
"""

from concurrent.futures import ProcessPoolExecutor
from dataclasses import replace
import functools
import itertools
import multiprocessing
import os
import pickle
import signal
import threading

from rclpy.qos import DurabilityPolicy, QoSProfile
from std_msgs.msg import String
from trajectory_msgs.msg import JointTrajectory
from vts_control.core.trajectory_commands import CommandRejected
from vts_control.nodes import topics
from vts_control.nodes.command_bytes import (
    parse_multisine_bytes, parse_trajectory_bytes, stamped)
from vts_control.nodes.guard import MAX_MESSAGE_BYTES, size_refusal
from vts_control.nodes.scheduling import normal_scheduling

LATCHED = QoSProfile(depth=1, durability=DurabilityPolicy.TRANSIENT_LOCAL)
MAX_TRAJECTORY_BYTES = 4 << 20
KEPT_ECHOES = 4          # echoes of parsed commands not (yet) applied, kept at most
_worker = {}             # this worker process's state (empty in the controller's process)
_keys = itertools.count(1)
_echo_lock = threading.Lock()       # the spin thread keeps echoes, the main one takes them


def start_worker(results, names, domain_id, limits):
    """
    Create the pool, spawn its process and wait until its node listens; return the pool.

    ``results``: the sending end of a pipe the controller reads; ``names``: the resolved
    names of the two command topics, of ``~/accepted_trajectory`` (``'echo'``) and the
    controller's (``'namespace'``, ``'node'``). Call it on a thread of normal scheduling:
    the worker inherits the scheduling of the thread that spawns it.
    """
    pool = ProcessPoolExecutor(1, multiprocessing.get_context('spawn'), initializer=_init,
                               initargs=(results, names, domain_id, limits))
    pool.submit(int).result()          # the process is spawned (and set up) at the first task
    return pool


def _init(results, names, domain_id, limits):
    normal_scheduling()
    signal.signal(signal.SIGINT, signal.SIG_IGN)     # Ctrl-C reaches the group: the
    # controller stops its intake itself (stop_worker), and its end ends this one
    import rclpy
    from rclpy.executors import SingleThreadedExecutor
    from vts_control.nodes.transport import enlarge_receive_buffers, use_udp_user_data
    use_udp_user_data()
    context = rclpy.Context()
    # not the controller's command line (spawn hands it over): its -r __node:= would give
    # this node the controller's name, its parameter files would apply here
    rclpy.init(args=[], context=context, domain_id=domain_id)
    node = rclpy.create_node(f'{names["node"]}_intake', namespace=names['namespace'],
                             context=context, start_parameter_services=False,
                             use_global_arguments=False)
    _worker.update(results=results, limits=limits, echoes={},
                   publisher=node.create_publisher(JointTrajectory, names['echo'], LATCHED))
    for topic, kind, parse, most in (
            (topics.MULTISINE, String, parse_multisine_bytes, MAX_MESSAGE_BYTES),
            (topics.TRAJECTORY, JointTrajectory, parse_trajectory_keeping_echo,
             MAX_TRAJECTORY_BYTES)):
        node.create_subscription(kind, names[topic],
                                 functools.partial(_on_command, topic, parse, most), 10,
                                 raw=True)
    enlarge_receive_buffers(node.get_logger().warning)      # big commands come in bursts
    executor = SingleThreadedExecutor(context=context)
    executor.add_node(node)
    spin = threading.Thread(target=executor.spin, name='vts_intake_spin', daemon=True)
    spin.start()
    _worker.update(node=node, context=context, executor=executor, spin=spin)
    parent = multiprocessing.parent_process()
    if parent is not None:       # a killed controller: its intake ends too, at once
        threading.Thread(target=_exit_with, args=(parent,), name='vts_intake_parent',
                         daemon=True).start()


def _exit_with(parent):
    parent.join()                # returns when the controller's process has ended
    os._exit(0)


def stop_worker():
    """Leave the graph cleanly (call before the pool's shutdown; its exit alone does not)."""
    _worker['executor'].shutdown(timeout_sec=5.0)
    _worker['spin'].join(timeout=5.0)
    _worker['node'].destroy_node()
    _worker['context'].try_shutdown()


def _on_command(topic, parse, most, data):
    """Take one command message (bytes): tell the controller what it is, or why not."""
    try:
        refusal = size_refusal(data, most)
        if refusal:
            _send(('rejected', topic, refusal))
            return
        command, what = parse(data, _worker['limits'])
        _send(('command', topic, command, what))
    except CommandRejected as error:
        _send(('refused', topic, str(error)))
    except Exception as error:   # noqa: B902 - nothing escapes; the controller reports it
        _send(('failed', topic, f'{type(error).__name__}: {error}'))


def _send(item):
    try:
        send_pieces(_worker['results'], item)
    except OSError:              # the controller is gone (killed): so is its intake
        os._exit(0)


def send_pieces(connection, item):
    """
    Send ``item`` as a small pickle and its arrays' buffers one by one (pickle protocol 5).

    Read with :func:`receive_pieces`. Whole, a 10,000-point spline is one 0.9 MB unpickle,
    one C call that holds the receiving process's GIL for about 0.8 ms (the 1 kHz path's in
    a composed graph); in pieces the longest hold is one buffer's copy.
    """
    buffers = []
    head = pickle.dumps(item, protocol=5, buffer_callback=buffers.append)
    views = [buffer.raw() for buffer in buffers]
    connection.send((head, [view.nbytes for view in views]))
    for view in views:
        connection.send_bytes(view)


def receive_pieces(connection):
    """Return the next item :func:`send_pieces` sent (its arrays writable, as sent)."""
    head, sizes = connection.recv()
    parts = [bytearray(size) for size in sizes]
    for part in parts:
        connection.recv_bytes_into(part)
    return pickle.loads(head, buffers=parts)


def set_limits(limits):
    """Parse the commands that come from now on with ``limits`` (a live parameter changed)."""
    _worker['limits'] = limits


def parse_trajectory_keeping_echo(data, limits):
    """Parse like :func:`parse_trajectory_bytes`; keep the echo here, return its key."""
    command, what = parse_trajectory_bytes(data, limits)
    key, echoes = next(_keys), _worker['echoes']
    with _echo_lock:
        echoes[key] = command.echo
        while len(echoes) > KEPT_ECHOES:
            echoes.pop(next(iter(echoes)))
    return replace(command, echo=key), what


def publish_echo(echo, start):
    """
    Publish the echo (kept under the key ``echo``, or bytes) stamped with ``start``.

    Return whether there was one to publish (a key is used once).
    """
    with _echo_lock:
        data = echo if isinstance(echo, bytes) else _worker['echoes'].pop(echo, None)
    if data is None:
        return False
    _worker['publisher'].publish(stamped(data, start))
    return True
