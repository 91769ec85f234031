"""
The link controller's live gains: checked on the sampled, delayed loop, applied on its path.

A gain change is checked for stability at every stiffness of the rod and at the commands'
latency (:func:`~vts_control.core.gain_check.validate_gains`), which takes tens of
milliseconds (34 ms for the observer law on the development machine). In lock-step, and
before the first state, the check runs in the on-set callback and an unstable change is
refused there, as control_toolbox's ``PidROS`` does; the clock waits. In real time that
callback runs on the 1 kHz path (processes: the node's one executor thread; composed: under
the lock the tick waits for), and the loop would stop for the whole check, most of the
drive watchdog's 50 ms. So there the on-set callback checks the ranges only, the stability
check runs on a helper thread (:meth:`~.trajectory_intake.TrajectoryIntake.run_off_path`),
and the next state applies the gains it found stable. Gains it finds unstable are refused
on ``~/status`` with the check's text and the parameters set back to the gains in force.
"""

from dataclasses import fields

from rclpy.parameter import Parameter
from vts_control.core.errors import UnstableGainsError
from vts_control.core.gain_check import validate_gains

PREFIX = 'gains'


class GainUpdates:
    """Checks and applies the ``gains.*`` group of a link controller node (module docstring)."""

    def __init__(self, node):
        """``node``: the link controller (model, rod, delay, controller, intake, guard)."""
        self.node = node
        self.schedule = None            # the on-set check's result, for the post-set
        self.checked = []               # (gains, schedule) found stable off the path

    def inline(self):
        """Whether the check runs in the callback: before the first state, or in lock-step."""
        node = self.node
        return node.now is None or node.clock_watch.lockstep

    def on_set(self, gains):
        """On-set: the stability check now (raises, refusing the change) where it is inline."""
        if self.inline():
            self.schedule = self._validate(gains)

    def post_set(self, gains):
        """Post-set: apply now where the check was inline, else check on a helper first."""
        if self.inline():
            self.apply(gains, self.schedule)
        else:
            self.node.intake.run_off_path(lambda: self._check_off_path(gains))

    def poll(self):
        """On the path, each state: apply what the helper found stable."""
        while self.checked:
            self.apply(*self.checked.pop(0))       # list.pop / append are atomic

    def apply(self, gains, schedule):
        """Run the control law with ``gains`` (their ``schedule`` already checked)."""
        node = self.node
        node.controller.set_gains(gains, schedule, checked=True)
        node.source.gap_limit = gains.gap_limit

    def _validate(self, gains):
        node = self.node
        current = node.controller.gains if node.controller else None
        return validate_gains(node.model, node.rod, gains, node.delay, current)

    def _check_off_path(self, gains):
        node = self.node
        try:
            self.checked.append((gains, self._validate(gains)))
        except UnstableGainsError as error:
            running = node.controller.gains
            back = [Parameter(f'{PREFIX}.{f.name}', value=getattr(running, f.name))
                    for f in fields(running) if getattr(gains, f.name) != getattr(running, f.name)]
            node.guard.report(f'refused parameter {error}; set back to the gains in force')
            node.set_parameters(back)
