"""
The link controller's health: watchdogs, ``/diagnostics``, ``~/reset``, restarted states.

A mixin of :class:`~vts_control.nodes.link_controller.LinkControllerNode` (its
attributes: ``supervisor``, ``reference``, ``counts``, ``guard``, ...), kept apart so the
node file reads as the path of one state.
"""

import time

from vts_control.core.supervisor import FAULT
from vts_control.nodes import topics
from vts_control.nodes.fast_path import FastPath
from vts_control.nodes.messages import diagnostics_bytes, NANOSECONDS
from vts_control.nodes.source import other_publishers, publishers_line


class LinkHealth:
    """Watchdogs, diagnostics and recovery of the link controller node."""

    def new_session(self, stamp_ns):
        """Start over, holding: the states restarted (a rebooted driver, time set back)."""
        self.guard.report(f'joint states restarted at {stamp_ns / NANOSECONDS:.3f} s (before '
                          f'{self.last_stamp / NANOSECONDS:.3f} s): re-entering from the '
                          f'measured motion and holding; send the trajectory again')
        self.reference.piece = self.reference.target = None
        self.intake.echo_hold('joint states restarted')
        self.controller.reset()
        self.supervisor.last_time = None
        self.supervisor.mode = 'hold' if self.supervisor.mode != FAULT else FAULT

    def on_reset(self, request, response):
        """Service ``~/reset``: leave a fault for a hold of the measured motion."""
        response.success, response.message = self.supervisor.reset()
        self.guard.say(f'reset: {response.message}')
        if response.success:
            self.reference.target = None
            self.intake.echo_hold('reset after a fault')
            self.report_diagnostics(*self.level())
        return response

    def level(self):
        """Return the diagnostic level and message for the current mode."""
        supervisor = self.supervisor
        if supervisor.mode == FAULT:
            return 'ERROR', f'fault: {supervisor.reason}; drive on the damped hold'
        if self.intruders:
            return 'WARN', (f'second publisher on joint_states ignored: '
                            f'{", ".join(self.intruders)}')
        return 'OK', f'{supervisor.mode}: tracking {self.reference.description}'

    def on_mode_change(self, before):
        """Say what the supervisor did, on ~/status and /diagnostics."""
        level, message = self.level()
        if self.supervisor.mode == FAULT:
            self.guard.report(f'FAULT at t = {self.now:.3f} s: {self.supervisor.reason}; the '
                              f'drive holds, damped; call ~/reset, then send a new command')
            self.intake.echo_hold(f'fault: {self.supervisor.reason}')
        self.report_diagnostics(level, message)

    # --- watchdogs --------------------------------------------------------------------
    def check_stale(self):
        """
        Real time: joint states older than ``state_timeout`` (wall): ERROR, and say who acts.

        No command is sent then: a command answers one state (``docs/topics.md``), and the
        driver refuses one that answers none (the simulator: off its period grid, or older
        than its watchdog), so the drive's watchdog is what stops the torque (the
        simulator's zeroes the current 50 ms after the last command). Off in lock-step (a
        ``/clock`` publisher exists): simulated time may pause.
        """
        if self.last_state_wall is None or self.stale or self.clock_watch.lockstep:
            return
        if time.monotonic() - self.last_state_wall > self.state_timeout:
            self.stale = True
            self.counts['stale'] += 1
            self.report_diagnostics('ERROR', f'joint states older than {self.state_timeout:g} '
                                    's: no state to answer; the drive watchdog stops the '
                                    'torque')

    def check_sources(self):
        """Report a second publisher on joint_states (its states are refused by the rules)."""
        intruders = other_publishers(self, self.resolve_topic_name(topics.JOINT_STATES))
        if intruders != self.intruders:
            self.guard.report(publishers_line('joint_states', intruders,
                                              "only the source's states are used"))
            self.intruders = intruders
            self.report_diagnostics(*self.level())

    def report_diagnostics(self, level, message):
        """Publish one status on /diagnostics (built and sent off the 1 kHz path)."""
        values = {**self.counts, 'mode': self.supervisor.mode,
                  'faults': self.supervisor.faults, 'reason': self.supervisor.reason,
                  'reference': self.reference.description,
                  'refused_states': self.source.refused,
                  'rejected_messages': sum(self.guard.rejected.values()),
                  'callback_errors': self.guard.errors,
                  'compute_max_ms': f'{1e3 * self.compute_max:.3f}',
                  'command_intake_max_ms': f'{1e3 * self.intake.take_path_max():.3f}'}
        self.compute_max, stamp = 0.0, self.last_stamp
        self.guard.outbox.post(lambda: FastPath.publish(
            self, self.diag_pub, diagnostics_bytes(self, stamp, level, message, values)))
