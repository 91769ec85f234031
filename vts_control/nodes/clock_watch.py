"""Whether the graph runs in lock-step: a ``/clock`` publisher exists."""

from rclpy.clock import Clock, ClockType
from vts_control.nodes import topics

REFRESH_S = 0.2


class LockstepWatch:
    """``lockstep`` is True while a ``/clock`` publisher exists; asked every 0.2 s (steady)."""

    def __init__(self, node, guard):
        """Watch from ``node``, its callbacks under ``guard``; asks once now."""
        self.node, self.listeners, self.lockstep = node, [], False
        node.create_timer(REFRESH_S, guard.wrap(self.refresh, 'clock check'),
                          clock=Clock(clock_type=ClockType.STEADY_TIME))
        # composed, the sim is made first in the same context: its /clock is known at once
        self.refresh()

    def add_listener(self, on_change):
        """Call ``on_change(lockstep)`` at each change (and now, with the present value)."""
        self.listeners.append(on_change)
        on_change(self.lockstep)

    def refresh(self):
        """Ask the graph now; return whether it runs in lock-step."""
        lockstep = bool(self.node.count_publishers(topics.CLOCK))
        if lockstep != self.lockstep:
            self.lockstep = lockstep
            for on_change in self.listeners:
                on_change(lockstep)
        return lockstep
