"""
The reference generator of the link controller: which piece is tracked, and transitions.

Commands (:mod:`vts_control.core.trajectory_commands`) become pieces of
:mod:`vts_control.core.reference`, always entered through a smooth blend from whatever is
being tracked, so q_l,d and its derivatives up to the 4th stay continuous.
"""

from vts_control.core.reference import Blend, Braking, Hold, Oscillation, Shifted
from vts_control.core.trajectory_commands import MultisineCommand, SplineCommand, StopCommand


class ReferenceGenerator:
    """Holds the tracked piece; ``start`` it from the measured state, then feed commands."""

    def __init__(self, default_ramp=1.0):
        """Nothing is tracked until :meth:`start`."""
        self.piece = None
        self.default_ramp = default_ramp
        self.description = 'idle'

    @property
    def started(self):
        """Tell whether a reference exists yet."""
        return self.piece is not None

    def start(self, motion, now):
        """
        Begin bumplessly from the measured link motion (also after a restart mid-run).

        ``motion`` = (q, qdot, qdd, q3, q4) as estimated from the measurement. An
        oscillating link (the usual case mid-run) continues as the harmonic motion that
        matches it, whose amplitude then fades to a hold over twice the default ramp;
        otherwise a polynomial brings it to rest. Either way the first reference equals
        the measured motion, so the first torque equals the one already applied.
        """
        ramp = max(2.0 * self.default_ramp, 1.0)
        oscillation = Oscillation.fit(motion, now)
        if oscillation is None:
            self.piece = Braking(motion, now, ramp)
        else:
            self.piece = Blend(oscillation, Hold(oscillation.centre), now, ramp)
        self.description = 'hold'

    def apply(self, command, now):
        """Blend into a validated command at ``now`` (or at its start time)."""
        current = self.piece
        if isinstance(command, StopCommand):
            target = Hold(self.derivatives(now)[0])
            self.piece = Blend(current, target, now, command.ramp)
            self.description = 'hold'
        elif isinstance(command, MultisineCommand):
            t0 = now if command.start is None else max(command.start, now)
            motion = Shifted(command.multisine, t0)
            if command.duration is not None:
                end = t0 + command.duration
                motion = Blend(motion, Hold(float(motion.derivatives(end)[0])), end,
                               command.ramp)
            self.piece = Blend(current, motion, t0, command.ramp)
            self.description = 'multisine'
        elif isinstance(command, SplineCommand):
            self.piece = Blend(current, command.trajectory(now), now, command.ramp)
            self.description = 'trajectory'
        else:
            raise TypeError(f'unknown command {command!r}')

    def derivatives(self, t):
        """Return q_l,d..q_l,d^(4) at ``t``, dropping finished blends."""
        while isinstance(self.piece, Blend) and self.piece.finished(t):
            self.piece = self.piece.new
        return self.piece.derivatives(t)
