"""
The simulator's command input: each command checked, then scheduled by the clock's rules.

A mixin of :class:`~vts_sim_node.node.VtsSimNode` (its attributes: ``limits``, ``actuator``,
``clock``, ``faults``, ``settings``, ``counts``, ``guard``, ...). A command answers one
published state (its stamp), the first answer wins, and a second publisher is reported.
"""

from vts_control.nodes.messages import NANOSECONDS
from vts_control.nodes.source import other_publishers, publishers_line
from vts_sim_node.commands import CommandError, parse_command


class CommandInput:
    """Validation and scheduling of ``drive/command`` and ``bearing/command``."""

    def answered_stamp(self, axis):
        """Return the stamp of the newest valid command of ``axis`` (None: none yet)."""
        return self.answered_stamps[axis]

    def on_command(self, axis, msg):
        """Validate a command; schedule it by the latency model; let the clock go on."""
        limit, unit = self.limits[axis]
        try:
            value, clamped = parse_command(msg.name, msg.position, msg.velocity, msg.effort,
                                           axis, limit, unit)
        except CommandError as error:
            self.counts['rejected'] += 1
            self.guard.report(f'rejected {axis} command: {error}; keeping '
                              f'{self.actuator.newest(axis):g} {unit}')
            return
        problem = self.stamp_problem(axis, msg.stamp_ns)
        if problem:
            self.counts['rejected'] += 1
            self.guard.report(f'rejected {axis} command: {problem}')
            return
        self.counts[f'{axis}_commands'] += 1
        if clamped:
            self.counts['clamped'] += 1
            self.guard.report(f'clamped {axis} command {msg.effort[0]:g} {unit} to the '
                              f'limit {value:g} {unit}')
        if self.lockstep:
            self._schedule_lockstep(axis, value, msg.stamp_ns)
            self.clock.on_command(axis, msg.stamp_ns)
        else:
            with self.clock.lock:        # the tick thread reads the schedule
                # latched at the next tick: it acts from the end of the period being run
                now = self.actuator.time
                self.actuator.command(axis, value, now + self.period, now)
                self.answered_stamps[axis] = msg.stamp_ns
            if axis == 'drive':
                self.clock.on_command(msg.stamp_ns)
                self.guard.slack.answered()    # the period's answer is in: helpers may run

    def stamp_problem(self, axis, stamp_ns):
        """
        Return why a command's stamp answers no state of this sim ('' if it does).

        A command answers one published state: its stamp sits on the period grid, is not in
        the future, not older than the watchdog timeout, and newer than the last command of
        that axis. The first answer to a state wins; a second one (another publisher) is
        refused.
        """
        if not self.started:
            return 'the clock has not started'
        step, rest = divmod(stamp_ns - self.stamp_ns(0), self.period_ns)
        when = f'stamp {stamp_ns / NANOSECONDS:.6f} s'
        if rest:
            return f'{when} answers no state (off the {self.period * 1e3:g} ms grid)'
        if step > self.actuator.step:
            return (f'{when} is newer than the newest state '
                    f'{self.stamp_ns() / NANOSECONDS:.6f} s')
        if (self.actuator.step - step) * self.period > self.settings.watchdog_timeout:
            return (f'{when} answers a state older than the watchdog timeout '
                    f'{self.settings.watchdog_timeout:g} s')
        last = self.answered_stamps[axis]
        if last is not None and stamp_ns <= last:
            return (f'{when}: the {axis} command for that state came already (a second '
                    f'publisher?)')
        return ''

    def check_publishers(self):
        """Report more than one publisher on a command topic (a second one is refused)."""
        for axis, subscription in self.command_subs.items():
            names = other_publishers(self, subscription.topic_name)
            if names != self.intruders.get(axis, []):       # a change: one of them is not []
                self.guard.report(publishers_line(f'{axis}/command', names, 'only the first '
                                                  'answer to each state is used'))
                self.intruders[axis] = names

    def _schedule_lockstep(self, axis, value, stamp_ns):
        """Lock-step: the command stamped t takes effect at t + command_delay."""
        step = int(round(stamp_ns / self.period_ns))
        if self.faults.ignores_command(step, axis):
            self.counts['ignored'] += 1
            return
        stamp = stamp_ns / NANOSECONDS
        effect = stamp + self.settings.command_delay + self.faults.extra_delay(step)
        self.actuator.command(axis, value, effect, min(stamp, self.actuator.time))
        self.answered_stamps[axis] = stamp_ns
