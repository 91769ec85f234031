"""Whether the graph runs in lock-step: a ``/clock`` publisher exists."""

from rclpy.clock import Clock, ClockType
from vts_control.nodes import topics

REFRESH_S = 0.2


class LockstepWatch:
    """``lockstep`` is True while a ``/clock`` publisher exists; asked every 0.2 s (steady)."""

    def __init__(self, node, on_change=None):
        """Watch from ``node`` (which has a guard); ``on_change(lockstep)`` on each change."""
        self.node, self.on_change, self.lockstep = node, on_change, False
        node.create_timer(REFRESH_S, node.guard.wrap(self.refresh, 'clock check'),
                          clock=Clock(clock_type=ClockType.STEADY_TIME))

    def refresh(self):
        """Ask the graph now; return whether it runs in lock-step."""
        lockstep = bool(self.node.count_publishers(topics.CLOCK))
        if lockstep != self.lockstep:
            self.lockstep = lockstep
            if self.on_change is not None:
                self.on_change(lockstep)
        return lockstep
