"""
Speed of the node graph, for ``bench_sim.py``.

Lock-step steps/s composed (one process, one executor; one or several actuators under one
clock) and in processes, and the real-time graph's period jitter and CPU per node.
"""

import os
import re
import signal
import subprocess
import time

import numpy as np

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


def _probe_clock(seconds, topic='/clock'):
    """Count messages on ``topic`` for ``seconds`` s from a separate node; return per second."""
    import rclpy
    from rclpy.experimental import EventsExecutor
    from rclpy.task import Future
    from rosgraph_msgs.msg import Clock
    from sensor_msgs.msg import JointState
    from vts_control.nodes.runner import spin_until
    context = rclpy.Context()
    rclpy.init(context=context)
    node = rclpy.create_node('bench_probe', context=context)
    arrivals = []
    kind = Clock if topic == '/clock' else JointState
    node.create_subscription(kind, topic, lambda _: arrivals.append(time.perf_counter()), 100)
    executor = EventsExecutor(context=context)
    executor.add_node(node)
    first = Future()
    node.create_timer(0.01, lambda: arrivals and not first.done() and first.set_result(1))
    spin_until(executor, first, 60.0)
    arrivals.clear()
    spin_until(executor, Future(), seconds)
    executor.shutdown(timeout_sec=2.0)
    node.destroy_node()
    context.try_shutdown()
    return np.array(arrivals)


def lockstep_composed(seconds=5.0, full=True, controller='link', sim_time=False, actuators=1):
    """
    Steps/s of the composed lock-step graph on one EventsExecutor.

    ``full``: the whole node set; otherwise the simulator, a drive controller (``link``:
    the link controller, ``hold``: a PD hold) and a bearing hold (the graph of the
    simulated-hardware issue). ``sim_time``: every node on /clock (the default graph
    runs only the clock readers on it). ``actuators``: that many full node sets in
    namespaces /a0, /a1, ... stepped together by one clock master.
    """
    import rclpy
    from rclpy.task import Future
    from vts_control.bringup.composed import ComposedGraph
    from vts_control.bringup.graph import Edge, EDGES, NodeSpec, NODES
    from vts_control.nodes.runner import spin_until
    if full:
        specs, edges = NODES, EDGES
    else:
        hold = NodeSpec('hold_controller', 'hold_controller',
                        'vts_control.nodes.hold_controller', 'HoldController', False)
        specs = NODES[:2] + (hold,) if controller == 'link' else (NODES[0], hold)
        drive = 'link_controller' if controller == 'link' else 'hold_controller'
        edges = (Edge('/vts/joint_states', 'vts_sim_node', drive),
                 Edge('/vts/drive/command', drive, 'vts_sim_node'))
    overrides = {'hold_controller': {'axes': ['bearing'] if controller == 'link' or full
                                     else ['drive', 'bearing']}}
    if sim_time:
        for spec in specs[1:]:
            overrides.setdefault(spec.name, {})['use_sim_time'] = True
    namespaces = [f'/a{i}' for i in range(actuators)] if actuators > 1 else ['/vts']
    graph = ComposedGraph(lockstep=True, context=rclpy.Context(), specs=specs, edges=edges,
                          overrides=overrides, namespaces=namespaces)
    try:
        graph.connect()
        sim = graph.nodes['vts_sim_node']
        graph.start_clock()
        spin_until(graph.executor, Future(), 1.0)
        start_step, start = sim.step, time.perf_counter()
        spin_until(graph.executor, Future(), seconds)
        return (sim.step - start_step) / (time.perf_counter() - start)
    finally:
        graph.close()


def _vts_up(*args):
    from realtime_runs import env, vts     # this checkout's code, in this process's domain
    return subprocess.Popen(vts('up', '--processes', *args), stdout=subprocess.PIPE,
                            stderr=subprocess.STDOUT, text=True, cwd=ROOT,
                            env=env(os.environ.get('ROS_DOMAIN_ID', '0')))


def _pids(up):
    pids = {}
    for line in up.stdout:
        match = re.search(r'started /\w+/(\w+) \(pid (\d+)\)', line)
        if match:
            pids[match.group(1)] = int(match.group(2))
        if 'clock started' in line:
            return pids
    return pids


def _cpu_seconds(pid):
    with open(f'/proc/{pid}/stat') as stream:
        fields = stream.read().rsplit(')', 1)[1].split()
    return (int(fields[11]) + int(fields[12])) / os.sysconf('SC_CLK_TCK')


def lockstep_processes(seconds=5.0):
    """Steps/s of the lock-step graph with one process per node (counted on /clock)."""
    up = _vts_up('--lockstep')
    try:
        _pids(up)
        arrivals = _probe_clock(seconds)
        return len(arrivals) / seconds
    finally:
        up.send_signal(signal.SIGINT)
        up.communicate(timeout=30)


def realtime(seconds=5.0):
    """Real-time graph at 1 kHz: (on-time share, jitter p50, p99 in ms, CPU share per node)."""
    up = _vts_up()
    try:
        pids = _pids(up)
        cpu0 = {name: _cpu_seconds(pid) for name, pid in pids.items()}
        arrivals = _probe_clock(seconds, '/vts/joint_states')
        cpu = {name: (_cpu_seconds(pid) - cpu0[name]) / seconds for name, pid in pids.items()}
    finally:
        up.send_signal(signal.SIGINT)
        up.communicate(timeout=30)
    periods = np.diff(arrivals) * 1e3
    jitter = np.abs(periods - 1.0)
    on_time = float(np.mean(jitter < 0.5)) if periods.size else 0.0
    rate = len(arrivals) / seconds
    return on_time, float(np.percentile(jitter, 50)), float(np.percentile(jitter, 99)), cpu, rate
