"""
A restarted link-controller process without ROS, as the node runs it (see closed_loop.py).

Used by :func:`closed_loop.run` for ``Scenario.restart``.
"""

from vts_control.core.entry_window import EntryWindow
from vts_control.core.link_control import LinkController
from vts_control.core.motion_estimate import link_motion_estimate
from vts_control.core.reference_generator import ReferenceGenerator


class Restarted:
    """
    A restarted process's link controller, as the node runs it (a controller-like object).

    It starts from the measured motion, starts again from the motion fitted over the next
    states (:class:`EntryWindow`), and blends into the commands given to it.
    """

    def __init__(self, controller, ramp, measured, t, rejoin_acceleration):
        """Make a new controller like ``controller``; start at the state ``measured`` at t."""
        self.controller = LinkController(controller.model, controller.rod, controller.gains,
                                         controller.delay)
        self.generator = ReferenceGenerator(ramp, rejoin_acceleration)
        self.generator.start(link_motion_estimate(measured, controller.model, controller.rod),
                             t)
        self.entry = EntryWindow(t, measured)

    def command(self, t, _reference, measured):
        """Answer one state (the reference is this process's own)."""
        if self.entry is not None and t > self.entry.times[-1] and self.entry.add(t, measured):
            self.generator.restart(self.entry.motion(self.controller.model,
                                                     self.controller.rod), t)
            self.entry = None
        return self.controller.command(t, self.generator.derivatives, measured)

    def apply(self, command, t):
        """Blend into ``command`` now."""
        self.generator.apply(command, t)

    def set_harmonics(self, frequencies):
        """Pass the tones on to the controller."""
        self.controller.set_harmonics(frequencies)

    def derivatives(self, t):
        """Return the reference at ``t``."""
        return self.generator.derivatives(t)
