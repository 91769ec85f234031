"""
Whether the graph runs in lock-step: a simulator (node ``vts_sim_node``) publishes ``/clock``.

``/clock`` is global: any other publisher of it (``ros2 bag play --clock``, another
simulator of the robotics stack) says nothing about this graph, and counted as lock-step
it switched a real-time controller's stale-state check off and its status lines inline.
"""

from rclpy.clock import Clock, ClockType
from vts_control.nodes import topics

REFRESH_S = 0.2
#: the node name of the simulator, whose /clock alone makes a lock-step graph; a publisher
#: whose node is not known yet counts too (a process just started learns the names of the
#: others' endpoints some time after the endpoints: a restarted controller in lock-step took
#: the real-time route for good, and its re-entry peaked at 16.7 N*m)
SIM_NODE, UNKNOWN = 'vts_sim_node', '_NODE_NAME_UNKNOWN_'


class LockstepWatch:
    """``lockstep`` is True while a simulator publishes ``/clock``; asked every 0.2 s (steady)."""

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
        lockstep = (bool(self.node.count_publishers(topics.CLOCK)) and any(
            info.node_name in (SIM_NODE, UNKNOWN)
            for info in self.node.get_publishers_info_by_topic(topics.CLOCK)))
        if lockstep != self.lockstep:
            self.lockstep = lockstep
            for on_change in self.listeners:
                on_change(lockstep)
        return lockstep
