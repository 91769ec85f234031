"""
Health you can see: ``vts up`` prints a live line per actuator and a summary at the end.

The figures come from the simulators' ``/diagnostics`` (:mod:`vts_sim_node.diagnostics`):
states/s, deadline misses, command latency p50/p99, the share of states whose command was
applied at the next tick, watchdog trips; and from the controllers' statuses (faults).
"""

from diagnostic_msgs.msg import DiagnosticArray
from rclpy.clock import Clock, ClockType
from vts_control.nodes import topics
from vts_control.nodes.cdr import CdrError
from vts_control.nodes.diagnostics_cdr import decode_diagnostics


class HealthMonitor:
    """Collect /diagnostics of every actuator; print a line every ``every`` s."""

    def __init__(self, node, namespaces, log, every=2.0):
        """Subscribe ``node`` to /diagnostics; print through ``log``."""
        self.node, self.namespaces, self.log = node, tuple(namespaces), log
        self.sims = {topics.resolve(ns, 'vts_sim_node'): ns for ns in self.namespaces}
        self.latest = {}              # namespace -> {key: value} of its simulator
        self.levels = {}              # status name -> (level, message) of every node
        self.refused = 0              # messages on /diagnostics that did not decode
        # taken as bytes and read in plain Python: in a composed graph rclpy's conversion
        # of each message would hold the GIL beside the 1 kHz thread
        node.create_subscription(DiagnosticArray, topics.DIAGNOSTICS, self.on_diagnostics, 50,
                                 raw=True)
        if every > 0:
            node.create_timer(every, self.print_line,
                              clock=Clock(clock_type=ClockType.STEADY_TIME))

    def on_diagnostics(self, data):
        """Keep the newest status of every node; the simulators' values by namespace."""
        try:
            statuses = decode_diagnostics(data)[1]
        except CdrError as error:    # another publisher's broken message: said once, counted
            self.refused += 1
            if self.refused == 1 and self.log is not None:
                self.log(f'/diagnostics: a message that does not decode is ignored ({error})')
            return
        for status in statuses:
            self.levels[status.name] = (status.level, status.message)
            namespace = self.sims.get(status.name)
            if namespace is not None:
                self.latest[namespace] = status.values

    def describe(self, namespace, total=False):
        """Return the figures of one actuator as one line (``total``: since the start)."""
        v = self.latest.get(namespace)
        if not v:
            return f'{namespace}: no diagnostics yet'
        if 'states_per_second' not in v and v.get('mode') == 'realtime':    # not started
            message = self.levels.get(topics.resolve(namespace, 'vts_sim_node'), ('', ''))[1]
            return f'{namespace}: real time, no periods yet ({message})'
        if 'states_per_second' not in v:
            return (f'{namespace}: lock-step, sim time {v.get("sim_time")} s, '
                    f'{v.get("steps_per_wall_second")} steps/s, timeouts '
                    f'{v.get("lockstep_timeouts")}, watchdog trips {v.get("watchdog_trips")}')
        suffix = '_total_ms' if total else '_ms'
        answered = 100.0 * float(v.get('answered_in_time', 'nan'))
        on_time = 100.0 * (1.0 - int(v.get('deadline_misses', 0)) / max(1, int(v.get(
            'periods', 0))))
        return (f'{namespace}: {v.get("states_per_second")} states/s, on time {on_time:.2f} % '
                f'(deadline misses {v.get("deadline_misses")}, lateness p99 '
                f'{v.get("lateness_p99_ms")} ms), command latency p50 '
                f'{v.get("command_latency_p50" + suffix)} / p99 '
                f'{v.get("command_latency_p99" + suffix)} / max '
                f'{v.get("command_latency_max_ms")} ms, applied next period {answered:.2f} %, '
                f'watchdog trips {v.get("watchdog_trips")}')

    def faults(self):
        """Return the statuses at ERROR (name: message)."""
        return [f'{name}: {message}' for name, (level, message) in sorted(self.levels.items())
                if level == 'ERROR']

    def print_line(self):
        """Print the live line of every actuator."""
        for namespace in self.namespaces:
            self.log(self.describe(namespace))

    def summary(self):
        """Print the summary since the start."""
        self.log('summary:')
        for namespace in self.namespaces:
            self.log('  ' + self.describe(namespace, total=True))
        for line in self.faults():
            self.log(f'  ERROR {line}')
