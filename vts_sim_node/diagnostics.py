"""
What the simulator reports on ``/diagnostics``: rates, the real-time loop, faults, limits.

In real time the loop is judged as a driver would judge it: the share of periods that ran
on time, the command latency (publication of a state to the arrival of its answer; p50,
p99, max over the last diagnostics period and since the start) and the share of states
whose answer was in hand at the next tick. ``vts up`` prints the same figures live.
"""

import time

from vts_control.nodes.fast_path import FastPath


def _ms(seconds):
    return f'{1e3 * seconds:.3f}'


def realtime_values(clock, elapsed):
    """Return the real-time loop's figures for the window of ``elapsed`` s just ended."""
    stats = clock.stats
    window = stats.take_window()
    p50, p99 = stats.percentiles(window)
    total50, total99 = stats.percentiles()
    answered = stats.answered / max(1, stats.answered + stats.late)
    rate = (stats.periods - stats.reported_periods) / max(elapsed, 1e-9)
    stats.reported_periods = stats.periods
    return {'states_per_second': f'{rate:.1f}', 'periods': stats.periods,
            'deadline_misses': stats.misses, 'max_lateness_ms': _ms(clock.max_lateness),
            'lateness_p99_ms': _ms(stats.lateness.percentiles((0.99,))[0]),
            'command_latency_p50_ms': _ms(p50), 'command_latency_p99_ms': _ms(p99),
            'command_latency_window_max_ms': _ms(max(window, default=float('nan'))),
            'command_latency_max_ms': _ms(stats.max_latency),
            'command_latency_p50_total_ms': _ms(total50),
            'command_latency_p99_total_ms': _ms(total99),
            'answered_in_time': f'{answered:.5f}', 'late_commands': stats.late}


def sim_diagnostics(node):
    """Return (level, message, values) of the simulator's diagnostic status."""
    actuator, now = node.actuator, time.monotonic()
    elapsed_total = max(now - node.wall_started, 1e-9)
    elapsed = max(now - node.last_diagnostics, 1e-9)
    node.last_diagnostics = now
    tripped = actuator.tripped if node.started else []
    level, message = 'OK', 'running' if node.started else 'waiting for the start'
    waiting = [axis for axis in tripped if actuator.watchdogs[axis].last is None]
    if tripped and waiting == tripped:       # the start: nothing commanded yet (no trip)
        level, message = 'WARN', (f'waiting for the first {" and ".join(waiting)} command; '
                                  f'the current stays zero')
    elif tripped:
        level = 'ERROR'
        message = (f'watchdog: no {" or ".join(tripped)} command for more than '
                   f'{node.settings.watchdog_timeout:g} s, current set to zero')
    elif any(node.intruders.values()):
        level, message = 'WARN', 'more than one publisher on a command topic: ' + '; '.join(
            f'{axis}: {", ".join(names)}' for axis, names in node.intruders.items() if names)
    elif actuator.plant.state.saturated or actuator.plant.state.end_stop:
        level, message = 'WARN', 'saturated or at an end stop'
    values = {'mode': node.settings.mode, 'sim_time': f'{actuator.time:.3f}',
              'steps_per_wall_second': f'{actuator.step / elapsed_total:.1f}',
              'stiffness': f'{actuator.plant.stiffness():.3f}',
              'end_stop': actuator.plant.state.end_stop,
              'watchdog_trips': sum(w.trips for w in actuator.watchdogs.values()),
              **{f'watchdog_trips_{axis}': w.trips for axis, w in actuator.watchdogs.items()},
              'saturated_steps': actuator.saturated_steps,
              'end_stop_steps': actuator.end_stop_steps,
              'callback_errors': node.guard.errors,
              'rejected_messages': sum(node.guard.rejected.values()), **node.counts}
    if node.lockstep:
        values.update({'paused': node.clock.paused, 'lockstep_timeouts': node.clock.timeouts,
                       'command_delay_ms': _ms(node.settings.command_delay)})
    elif node.started:
        values.update(realtime_values(node.clock, elapsed))
    outbox = FastPath.outbox_of(node)
    if outbox is not None:              # a composed graph: its DDS writes, off the tick
        values.update({'dds_write_max_ms': _ms(outbox.write_max),
                       'dds_outbox_dropped': outbox.dropped,
                       'dds_write_errors': outbox.failed})
    return level, message, values
