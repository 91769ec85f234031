"""
Benchmark of the stall beside a ROS 2 process that joins without the project's profile.

A real-time graph (``vts up --composed|--processes --rt-priority 50``, ``vts record``
beside it, 5 deg at 1.6 Hz, adaptation on) is joined, one after the other, by short-lived
plain rclpy processes, as ``ros2 service call`` or rqt would join it: each creates a node and
a client of ``/vts/stiffness_controller/enable``, waits for the service and, in the *call*
variants, calls it; then it leaves *cleanly* (destroys its node, ``rclpy.shutdown()``: its
participant announces that it leaves, as ``ros2 service call`` does) or *exits*
(``os._exit``: the others drop it once its lease expires). Half of them run without the
project's Fast DDS profile (*plain*: they announce shared-memory locators,
docs/realtime.md#transports), half with it exported. The variants take turns, repeated, so
the comparison comes from the same graph in the same minutes. Printed per variant: the
simulator's deadline misses per join (from ``/diagnostics``, over the joiner's life and
1.5 s after), the median and the worst, the joins with 100 or more, and the tick's longest
lateness first reached during one of them (a stall shows as a lateness of 0.1 s or more;
many late ticks as misses without it), and each join in which the tick first stood 50 ms or
more with the CPU time the host stole during it; the graph's watchdog trips (per variant,
and in the whole session, start-up included), the longest DDS write of the composed process
(:mod:`vts_control.nodes.dds_outbox`) and the CPU time the host stole in the whole session.

Usage: ``python bench/bench_join_stall.py [--processes] [--joins 6]`` (about 15 s per join).
"""

import argparse
import signal
import statistics
import subprocess
import sys
import time
from typing import NamedTuple

from domains import bench_domain
from realtime_runs import env, host_steal_ms, RealtimeRun
from vts_control.nodes.transport import ensure_localhost_discovery, PROFILE_VARIABLES

STALL = 100             # deadline misses in one join counted apart
STALL_LATENESS_MS = 50  # a tick this late stood still: its join is listed with the steal
JOINER = """
import rclpy
from std_srvs.srv import SetBool
rclpy.init()
node = rclpy.create_node('bench_joiner')
client = node.create_client(SetBool, '/vts/stiffness_controller/enable')
assert client.wait_for_service(timeout_sec=20.0), 'no enable service'
if {call}:
    reply = client.call_async(SetBool.Request(data=True))
    rclpy.spin_until_future_complete(node, reply, timeout_sec=10.0)
    assert reply.done() and reply.result().success, 'enable not answered'
if {clean}:
    node.destroy_node()
    rclpy.shutdown()
else:
    import os
    os._exit(0)
"""
#: (profile or plain, calls the service, leaves cleanly)
VARIANTS = (('plain', True, True), ('profile', True, True), ('plain', True, False),
            ('profile', True, False), ('plain', False, True), ('profile', False, True))


def joiner_env(domain, plain):
    """Return the joiner's environment: the run's, without the profile variables if ``plain``."""
    environment = env(domain)
    if plain:
        for variable in PROFILE_VARIABLES:
            environment.pop(variable, None)
    return environment


class Join(NamedTuple):
    """What one join cost the graph."""

    misses: int         # the simulator's deadline misses
    lateness: float     # ms: the tick's longest lateness if it grew meanwhile (else 0)
    steal: float        # ms: CPU time the host stole meanwhile (all CPUs)
    trips: int          # the drive's and bearing's watchdog trips


def one_join(driver, domain, plain, call, clean):
    """Start one joiner, listen until it ends and 1.5 s more; return its :class:`Join`."""
    values, steal = driver.sim_values(), host_steal_ms()
    before, latest = int(values['deadline_misses']), float(values['max_lateness_ms'])
    trips = int(values.get('watchdog_trips', 0))
    joiner = subprocess.Popen([sys.executable, '-c', JOINER.format(call=call, clean=clean)],
                              env=joiner_env(domain, plain == 'plain'))
    try:
        deadline = time.monotonic() + 40.0
        while joiner.poll() is None and time.monotonic() < deadline:
            driver.spin(0.1)
    finally:
        if joiner.poll() is None:
            joiner.kill()                  # started here, ended by its PID
        joiner.wait()
    driver.spin(1.5)                       # the simulator reports once a second
    if joiner.returncode != 0:
        raise RuntimeError(f'bench: a {plain} joiner ended with {joiner.returncode}')
    values = driver.sim_values()
    lateness = float(values['max_lateness_ms'])
    return Join(int(values['deadline_misses']) - before, lateness if lateness > latest else 0.0,
                host_steal_ms() - steal, int(values.get('watchdog_trips', 0)) - trips)


def session(processes, joins, domain):
    """Run the graph and the joins; return {variant: [Join]}, the sim's last values."""
    from driver import Driver
    run = RealtimeRun('figure9', domain, processes, priority=50)
    driver = Driver(domain)
    results = {variant: [] for variant in VARIANTS}
    try:
        recorder = run.bring_up(driver, detuned=False)
        driver.send([{'amplitude_deg': 5, 'frequency': 1.6}])
        driver.enable()
        driver.spin(3.0)
        for _ in range(joins):
            for variant in VARIANTS:
                results[variant].append(one_join(driver, domain, *variant))
        recorder.send_signal(signal.SIGINT)
        recorder.wait(timeout=60)
        return results, driver.sim_values()
    finally:
        driver.close()
        run.stop()


def describe(plain, call, clean):
    """Name a variant: profile or plain, what it does, how it leaves."""
    return (f'{plain:7s} ' + ('calls enable' if call else 'discovery only')
            + (', leaves cleanly' if clean else ', exits (os._exit)'))


def main(argv=None):
    """Run one session and print the misses per join, variant beside variant."""
    parser = argparse.ArgumentParser(description=__doc__.split('\n')[1])
    parser.add_argument('--processes', action='store_true', help='one process per node')
    parser.add_argument('--joins', type=int, default=6, help='joins of each variant')
    args = parser.parse_args(argv)
    ensure_localhost_discovery()
    steal = host_steal_ms()
    results, values = session(args.processes, args.joins, bench_domain(17, 1))
    steal = host_steal_ms() - steal
    mode = 'processes' if args.processes else 'composed'
    print(f'join stall, {mode}, SCHED_FIFO 50, recorder on ({args.joins} joins per variant):')
    for variant, joins in results.items():
        counts = [join.misses for join in joins]
        print(f'  {describe(*variant):41s}: deadline misses per join median '
              f'{statistics.median(counts):.0f}, worst {max(counts)}, joins with >= {STALL}: '
              f"{sum(c >= STALL for c in counts)} of {len(counts)}  {counts}; the tick's "
              f'longest lateness reached in them {max(j.lateness for j in joins):.1f} ms; '
              f'watchdog trips {sum(j.trips for j in joins)}')
    stalls = [(variant, join.lateness, join.steal) for variant, joins in results.items()
              for join in joins if join.lateness >= STALL_LATENESS_MS]
    print(f'  joins in which the tick first stood {STALL_LATENESS_MS:g} ms or more: '
          + ('; '.join(f'{late:.0f} ms late with {steal:.0f} ms stolen by the host '
                       f'({describe(*variant)})' for variant, late, steal in stalls)
             or 'none'))
    in_joins = sum(join.trips for joins in results.values() for join in joins)
    print(f'  watchdog trips: {values.get("watchdog_trips")} ({in_joins} in the joins); the '
          f'longest DDS write {values.get("dds_write_max_ms", "-")} ms (composed: off the '
          f'tick); the host stole {steal:.0f} ms of CPU in the session')


if __name__ == '__main__':
    main()
