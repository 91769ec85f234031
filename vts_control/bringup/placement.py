"""
Where ``vts up`` puts the 1 kHz nodes of each actuator, and whether the CPUs carry them.

``--rt-priority N``: SCHED_FIFO for the simulator at N and the controllers at N - 1 (every
thread of those processes). ``--rt-cpu C`` (processes): each actuator's simulator and link
controller, which take turns every period, on one CPU together (the first actuator's on C,
each next one's on the next lower CPU), the stiffness controllers on the CPUs left. The
default, ``auto``, is the last CPU this process may use, in real time on SCHED_FIFO with two
CPUs or more (over three full runs of ``bench/bench_realtime.py`` it met 4 of 6 of the
processes shares, plain SCHED_FIFO 1 of 6); ``off``: every node on every CPU. And a
one-line warning when the actuators need more CPUs in real time than ``vts up`` may use.
"""

import os

from vts_control.nodes import topics
from vts_control.nodes.scheduling import check_cpu, child_preexec, cpu_list

#: the 1 kHz nodes, each with how far below ``--rt-priority`` it runs
FAST_NODES = {'vts_sim_node': 0, 'link_controller': 1, 'stiffness_controller': 1}
#: the nodes that share ``--rt-cpu``: each answers the other within the period
PAIRED_NODES = ('vts_sim_node', 'link_controller')
#: CPUs one actuator takes in real time with its recorder, by mode (measured on 2 cores,
#: ``bench/bench_actuators.py``: processes about 1.0 for the nodes and 0.4 for the recorder;
#: two actuators composed left 30 % of 2 CPUs idle). Measured up to two actuators: a
#: composed graph's ticks also share one GIL, which this count of CPUs does not see
CPUS_PER_ACTUATOR = {True: 1.4, False: 0.7}
#: ``--rt-cpu`` besides a CPU number
AUTO, OFF = 'auto', 'off'


def crowding(options, cpus):
    """
    Return one line if the actuators need more CPUs in real time than ``cpus`` (else '').

    Two actuators in processes mode on 2 CPUs (``bench/bench_actuators.py``, five runs on
    SCHED_FIFO and one without): 6-99 % of the commands applied in the next period, watchdog
    trips in three runs, 1,100-4,000 states missing from the bag in four; composed, the
    same two kept every energy target.
    """
    count = len(options.namespaces)
    need = round(count * CPUS_PER_ACTUATOR[options.processes], 1)
    if options.lockstep or need <= cpus:
        return ''
    mode = '--processes' if options.processes else '--composed'
    advice = ('; --composed takes about half as much' if options.processes
              else '; run fewer actuators per machine')
    actuators = f'{count} actuator' + ('s' if count > 1 else '')
    return (f'warning: {mode} with {actuators} needs about {need:.1f} CPUs in real time '
            f'(recorder included) and this process may use {cpus}: the loops will miss '
            f'deadlines and the recorder lose states' + advice)


def pair_cpus(first, allowed, namespaces):
    """
    Return {namespace: CPU} of each actuator's :data:`PAIRED_NODES`.

    ``first`` for the first actuator, then the next lower CPU ``allowed`` (wrapping) for
    each next one.

    One pair takes about 0.8 of a CPU in real time; two pairs on one CPU answered 6 % of the
    states in the next period (``bench/bench_actuators.py``, 2 CPUs).
    """
    order = sorted(allowed, reverse=True)
    start = order.index(first)
    return {ns: order[(start + i) % len(order)] for i, ns in enumerate(namespaces)}


def first_pair_cpu(options, priority, allowed):
    """
    Return the CPU of the first actuator's :data:`PAIRED_NODES` (None: not pinned).

    ``auto`` pins only what was measured: processes in real time on SCHED_FIFO (``priority``
    granted) with two CPUs or more; without SCHED_FIFO the two would share one CPU under the
    normal scheduler, not measured.
    """
    if options.rt_cpu == OFF or not options.processes:
        return None
    if options.rt_cpu == AUTO:
        real_time = priority and not options.lockstep and len(allowed) > 1
        return max(allowed) if real_time else None
    return options.rt_cpu


def node_placement(options, priority, log):
    """
    Return {(namespace, node name): ``preexec_fn``} of the 1 kHz nodes (processes mode).

    SCHED_FIFO at ``priority`` (0: none) less :data:`FAST_NODES`' drop, and with a CPU
    (:func:`first_pair_cpu`) each actuator's :data:`PAIRED_NODES` on a CPU of its own from
    that one down (:func:`pair_cpus`) and the stiffness controllers on the CPUs left (on
    every CPU if none is); a CPU this process may not use: one line, and no node is pinned.
    """
    cpus = {}
    namespaces = [topics.normalize_namespace(ns) for ns in options.namespaces]  # as Supervisor
    allowed = os.sched_getaffinity(0)
    first = first_pair_cpu(options, priority, allowed)
    if first is not None:
        problem = check_cpu(first, allowed)
        if problem:
            log(f'{problem}; the nodes run on every CPU')
        else:
            pairs = pair_cpus(first, allowed, namespaces)
            others = (allowed - set(pairs.values())) or allowed
            cpus = {(ns, name): {pairs[ns]} if name in PAIRED_NODES else others
                    for ns in namespaces for name in FAST_NODES}
            log('the simulator and the link controller ' + ', '.join(
                f'of {ns} on CPU {cpu}' for ns, cpu in pairs.items())
                + f'; the stiffness controllers on CPU {cpu_list(others)}')
    return {(ns, name): child_preexec(max(1, priority - drop) if priority else 0,
                                      cpus.get((ns, name)))
            for ns in namespaces for name, drop in FAST_NODES.items()
            if priority or cpus}
