"""
Where a big trajectory's time goes beside the 1 kHz path, each step of its intake alone.

A 1 kHz Python loop on SCHED_FIFO 50 (the link controller's path: wake, ~0.1 ms of work)
records how late each period starts, while one step of the intake of a 10,000-point
trajectory runs on a helper thread of normal scheduling, as in the node: the parse in the
worker process and the latched restore echo's publish there (480 kB, one reader in another
process; submitted, the result taken off the pipe and unpickled by the pool's thread); the
trajectory parsed by the intake process (as if taken off its topic), which sends its spline
back in pieces, received here (``intake_worker.receive_pieces``); and, for comparison, what
this process did before: the spline unpickled whole (0.9 MB), the parse result with its
echo unpickled whole (1.4 MB), the echo published here. Each step runs REPEATS times, 0.3 s
apart; printed: its wall time and the loop's largest lateness while it ran (and 50 ms
after), beside the largest in the 0.25 s before it. In the graph the same steps meet the
DDS traffic and the other nodes; `realtime_documents.big_documents` measures that whole.

Run: ``python bench/intake_costs.py`` (about 30 s; nothing else running).
"""

import multiprocessing
import os
import pickle
import subprocess
import sys
import threading
import time

from domains import bench_domain
import numpy as np

REPEATS = 10
DOMAIN = bench_domain(16, 1)
READER = """
import rclpy
from trajectory_msgs.msg import JointTrajectory
from vts_control.nodes.trajectory_intake import LATCHED
from vts_control.nodes.transport import use_udp_user_data
use_udp_user_data()
rclpy.init()
node = rclpy.create_node('intake_costs_reader')
node.create_subscription(JointTrajectory, 'echo', lambda data: None, LATCHED, raw=True)
rclpy.spin(node)
"""


class Loop:
    """A 1 kHz loop on SCHED_FIFO that records (start time, lateness) of each period."""

    def __init__(self, priority=50):
        """Start it on a thread of its own."""
        self.records, self.stop = [], False
        self.granted = None
        self.thread = threading.Thread(target=self._run, args=(priority,), daemon=True)
        self.thread.start()

    def _run(self, priority):
        try:
            os.sched_setscheduler(threading.get_native_id(), os.SCHED_FIFO,
                                  os.sched_param(priority))
            self.granted = True
        except (OSError, AttributeError):
            self.granted = False
        due = time.monotonic() + 1e-3
        while not self.stop:
            time.sleep(max(0.0, due - time.monotonic()))
            now = time.monotonic()
            self.records.append((now, now - due))
            sum(range(200))                       # about 0.1 ms of Python, like the path
            due = max(due + 1e-3, now)

    def worst(self, begin, end):
        """Return the largest lateness (s) of the periods that started in [begin, end)."""
        return max((late for at, late in self.records if begin <= at < end), default=0.0)


def measure(loop, label, step):
    """Run ``step()`` REPEATS times on a normal helper thread; print the figures."""
    walls, during, before = [], [], []
    for _ in range(REPEATS):
        time.sleep(0.3)
        began = time.monotonic()
        helper = threading.Thread(target=step)
        helper.start()
        helper.join()
        ended = time.monotonic()
        time.sleep(0.05)
        walls.append(ended - began)
        during.append(loop.worst(began, ended + 0.05))
        before.append(loop.worst(began - 0.25, began))
    print(f'{label}: wall median {1e3 * np.median(walls):.2f} ms, max {1e3 * max(walls):.2f};'
          f' the loop late at most {1e3 * np.median(during):.2f} ms (median over the runs), '
          f'{1e3 * max(during):.2f} (max); in the quiet 0.25 s before '
          f'{1e3 * np.median(before):.2f} / {1e3 * max(before):.2f} ms', flush=True)


def main():
    """Measure each step and print one line per step."""
    root = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
    sys.path.insert(0, root)
    from vts_control.nodes.transport import ensure_localhost_discovery
    ensure_localhost_discovery()
    import rclpy
    from rclpy.serialization import serialize_message
    from realtime_documents import big_trajectory
    from trajectory_msgs.msg import JointTrajectory
    from vts_control.core.trajectory_commands import CommandLimits
    from vts_control.nodes.scheduling import short_gil_switch
    from dataclasses import replace
    from vts_control.nodes.command_bytes import parse_trajectory_bytes
    from vts_control.nodes.intake_worker import (
        _on_command, LATCHED, MAX_TRAJECTORY_BYTES, parse_trajectory_keeping_echo,
        publish_echo, receive_pieces, start_worker, stop_worker)
    from vts_control.nodes.transport import use_udp_user_data
    use_udp_user_data()
    reader = subprocess.Popen([sys.executable, '-c', READER], env={
        **os.environ, 'ROS_DOMAIN_ID': str(DOMAIN), 'PYTHONPATH': root},
        stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    rclpy.init(domain_id=DOMAIN)
    pool = None
    try:
        short_gil_switch()
        node = rclpy.create_node('intake_costs')
        publisher = node.create_publisher(JointTrajectory, 'echo', LATCHED)
        data, limits = serialize_message(big_trajectory()), CommandLimits(default_ramp=1.0)
        command = parse_trajectory_bytes(data, limits)[0]
        result = pickle.dumps((replace(command, echo=1), 'trajectory'))
        before = pickle.dumps((command, 'trajectory'))
        results, sending = multiprocessing.get_context('spawn').Pipe(duplex=False)
        pool = start_worker(sending, {'trajectory': '/costs/trajectory',
                                      'trajectory/multisine': '/costs/multisine',
                                      'echo': '/echo', 'namespace': '/', 'node': 'costs'},
                            DOMAIN, limits)
        pool.submit(int).result()
        echo_in_worker = (lambda: pool.submit(publish_echo, pool.submit(
            parse_trajectory_keeping_echo, data, limits).result()[0].echo, 1.0).result())
        echo_in_worker()                  # the reader matches the echo writer meanwhile
        deadline = time.monotonic() + 10.0
        while publisher.get_subscription_count() == 0 and time.monotonic() < deadline:
            time.sleep(0.05)
        loop = Loop()
        time.sleep(1.0)
        print(f'SCHED_FIFO 50 for the loop: {"granted" if loop.granted else "refused"}; '
              f'{len(data)} bytes of trajectory, a {len(command.echo)}-byte echo, a '
              f'{len(result)}-byte parse result ({len(before)} with the echo)', flush=True)
        measure(loop, 'nothing (the loop alone)', lambda: None)
        measure(loop, 'parse and echo in the worker process (submit to results)',
                echo_in_worker)
        measure(loop, 'parsed by the intake process, its spline received here in pieces',
                lambda: (pool.submit(_on_command, 'trajectory', parse_trajectory_keeping_echo,
                                     MAX_TRAJECTORY_BYTES, data), receive_pieces(results)))
        measure(loop, 'before: the spline unpickled whole', lambda: pickle.loads(result))
        measure(loop, 'before: the parse result with the echo unpickled whole',
                lambda: pickle.loads(before))
        measure(loop, 'before: the restore echo published in this process',
                lambda: publisher.publish(command.echo))
        loop.stop = True
    finally:
        if pool is not None:
            pool.submit(stop_worker).result()
            pool.shutdown()
        reader.terminate()
        reader.wait(timeout=30)
        rclpy.try_shutdown()


if __name__ == '__main__':
    main()
