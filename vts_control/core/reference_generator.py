"""
The reference generator of the link controller: which piece is tracked, and transitions.

Commands (:mod:`vts_control.core.trajectory_commands`) become pieces of
:mod:`vts_control.core.reference`, always entered through a smooth blend from whatever is
being tracked, so q_l,d and its derivatives up to the 4th stay continuous.
"""

import math

from vts_control.core.entry_correction import corrected, uncorrected
from vts_control.core.entry_pieces import Braking, Oscillation, rejoin, stop_weights
from vts_control.core.parameters import ModelParameters, RodParameters
from vts_control.core.reference import Blend, Hold
from vts_control.core.trajectory_commands import CommandLimits


#: default ramps over which a start out of a measured oscillation fades to a hold
FADE_RAMPS = 4.0
#: a start begins again (:meth:`ReferenceGenerator.restart`) only if the new fit's frequency
#: is within this fraction of the start's (offline, in closed loop: one tone within 4 %, the
#: noise of one state's fit; the dual sine 0.8 + 1.6 Hz 10-27 % at 13 of 16 phases)
REFIT_TOLERANCE = 0.05
#: a link still on its trajectory rejoins it (:func:`~vts_control.core.entry_pieces.rejoin`)
#: if that changes the reference's acceleration by at most this (rad/s^2): the torque of
#: about 1-2 N*m over the link's and drive's inertia, below the drive's Coulomb friction
REJOIN_ACCELERATION = 1.0
#: ... and, out of a tracked reference, its jerk by at most this (rad/s^3):
#: the drive's velocity by I_l q3 / K_s, 0.03 rad/s at 70.8 N*m/rad. At a start the
#: measured jerk is not checked: it carries the lost process's harmonic feed-forward, not a
#: motion off the trajectory (Figure 10 restarts: 1.01x the steady peak unchecked)
REJOIN_JERK = 2.5
#: the weights of a stop's torque (:meth:`Braking.gentlest`) for Table 1; the node passes
#: its own model's and rod's
STOP_WEIGHTS = stop_weights(ModelParameters(), RodParameters())


class ReferenceGenerator:
    """Holds the tracked piece; ``start`` it from the measured state, then feed commands."""

    def __init__(self, default_ramp=1.0, rejoin_acceleration=REJOIN_ACCELERATION,
                 stop_weights=STOP_WEIGHTS):
        """Nothing is tracked until :meth:`start` (``rejoin_acceleration`` 0: never rejoin)."""
        self.stop_weights = stop_weights
        self.piece = None
        self.last = (math.nan, None, None)      # (t, piece, derivatives) of the last call
        self.target = None           # the motion of the last command, once blended in
        self.reentry = None          # (end s, the commanded piece) while a re-entry runs
        self.fade = None             # (start, end) s of the fade out of a start's oscillation
        self.start_piece = None      # the fade a start built, until :meth:`restart`
        self.rejoined = None         # the piece a rejoin out of a start built, until restart
        self.start_motion = None     # the measured motion a start began from (at fade[0])
        self.default_ramp, self.rejoin_acceleration = default_ramp, rejoin_acceleration
        self.description = 'idle'

    @property
    def started(self):
        """Tell whether a reference exists yet."""
        return self.piece is not None

    def _from_measured(self, motion, now):
        """
        Return (piece, ramp): the measured motion continued, and the blend time out of it.

        A motion that is no tone, or a tone that would swing beyond the position a command
        may ask for (a link starting to move at 0.1 rad/s and 0.5 rad/s^2 fits a tone of
        0.1 Hz about 74 deg), is stopped as gently as it can be within the ramp
        (:meth:`Braking.gentlest`).
        """
        ramp = max(FADE_RAMPS * self.default_ramp, 1.0)
        oscillation = Oscillation.fit(motion, now)
        if oscillation is None or (abs(oscillation.centre) + oscillation.amplitude
                                   > CommandLimits.position):
            return Braking.gentlest(motion, now, ramp, self.stop_weights), ramp
        return oscillation, ramp

    def start(self, motion, now):
        """
        Begin bumplessly from the measured link motion (also after a restart or a reset).

        ``motion`` = (q, qdot, qdd, q3, q4) as estimated from the measurement. An
        oscillating link (the usual case mid-run) continues as the harmonic motion that
        matches it, whose amplitude then fades slowly to a hold (over :data:`FADE_RAMPS`
        default ramps: a restarted controller's trajectory, resent by ``vts up``, finds the
        link still nearly on it, and :meth:`apply` blends it back as slowly as it faded);
        otherwise a polynomial brings it to rest. Either way the first reference equals
        the measured motion, so the first torque equals the one already applied.
        """
        piece, ramp = self._from_measured(motion, now)
        self.start_motion = motion
        self.piece = piece if isinstance(piece, Braking) else Blend(
            piece, Hold(piece.centre), now, ramp)
        self.fade = None if isinstance(piece, Braking) else (now, now + ramp)
        self.start_piece = None if isinstance(piece, Braking) else self.piece
        self.target = self.reentry = self.rejoined = None
        self.description = 'hold'

    def _rejoin(self, motion, target, now, jerk_limit=math.inf):
        """Track ``target`` (the last command's motion) rejoined from ``motion`` (see rejoin)."""
        if self.rejoin_acceleration <= 0.0:
            return False
        piece = rejoin(motion, target, now, max(self.default_ramp, 0.1),
                       self.rejoin_acceleration, jerk_limit)
        if piece is None:
            return False
        self.piece, self.target, self.fade, self.start_piece = piece, target, None, None
        return True

    def reenter(self, motion, now, weights=None):
        """
        Re-enter bumplessly after a gap: from the measured motion back into the trajectory.

        Like :meth:`start`, but back into what the link was on (a command's blend, the
        command's motion, which runs on in time as if nothing had happened): that piece plus
        the measured motion's offset from it in q..q3, settled within twice the default ramp
        (:func:`~vts_control.core.entry_correction.corrected`; ``weights`` the torque's
        :func:`~vts_control.core.entry_pieces.stop_weights` at the present stiffness). So the
        drive's reference position and velocity (eq. (5)) start where the drive is. Before
        it, a link near the trajectory took its higher derivatives at once (a rejoin), one
        further off blended out of a tone fitted to the state (matching q, qdot and qdd, not
        the jerk); offline, worst of 12 phases (``bench/bench_restarts.py --events gap``),
        after 50 / 100 ms without states the dual sine 1.6 + 2.4 Hz peaked at 1.39 / 2.20x
        the steady torque (27 deg off its trajectory after 100 ms), Figure 7's at 1.14 /
        3.00x. If the correction would leave the positions a command may ask, the measured
        motion blends into the command as a start would.
        """
        if self.target is None:
            self.start(motion, now)
            return
        self.rejoined = None
        self.derivatives(now)                      # drops the blends that have finished
        commanded = self.commanded_piece()         # a re-entry does not change what was asked
        # a correction is made afresh from this motion, not stacked on the last one (a
        # re-entry at every state nested one piece per state)
        tracked = uncorrected(self.piece)
        ramp = max(2.0 * self.default_ramp, 1.0)
        piece = corrected(motion, tracked, now, ramp, weights or self.stop_weights)
        self.start_piece, self.fade = None, None
        if piece is not None:
            self.piece = piece
            self.reentry = (now + piece.duration,
                            self.target if tracked is self.target else commanded)
            return
        piece, _ = self._from_measured(motion, now)
        self.piece = Blend(piece, self.target, now, ramp)
        self.reentry = (now + ramp, self.target)

    def restart(self, motion, now):
        """
        Start again at ``now`` from a better measurement of the motion (the entry window).

        Only if the new fit's frequency is close to the start's (:data:`REFIT_TOLERANCE`):
        a switch jumps the reference's jerk and snap with omega^2, which costs more torque
        than the better velocity saves (in a dual sine, where one tone's fits differ from
        state to state, switching anyway peaked at 3.5x the steady torque offline). A
        command that came since the start still blends in, as it would have, from the new
        start, unless it rejoins the command from the better motion; a start that has
        rejoined its command (:meth:`apply`) rejoins it again from it. Return whether it
        started again.
        """
        piece, target, description, started = (self.piece, self.target, self.description,
                                               self.start_piece)
        self.start_piece, rejoined, self.rejoined = None, self.rejoined, None
        if rejoined is not None:
            return piece is rejoined and self._rejoin(motion, target, now)
        if started is None or not (piece is started or isinstance(piece, Blend)
                                   and piece.old is started and piece.new is target):
            return False                    # the start is gone, or more than one command came
        if piece is not started and self._rejoin(motion, target, now):
            return True                     # a command came in the window: rejoin it
        better = Oscillation.fit(motion, now)          # started.old: the start's oscillation
        if better is None or abs(better.omega / started.old.omega - 1.0) > REFIT_TOLERANCE:
            return False
        self.start(motion, now)
        self.start_piece = None
        if piece is not started:            # a command was blending in from the start
            self.piece = Blend(self.piece, target, piece.t0, piece.duration)
            self.target, self.fade, self.description = target, None, description
        return True

    def apply(self, command, now):
        """
        Blend into a validated command at ``now``; return its absolute start time (s).

        A start time in the past joins the motion in progress (its phase runs from that
        time); the blend itself always begins now, so nothing jumps. Such a command that
        comes while a start's oscillation fades (a restarted controller given back its
        trajectory) rejoins it if the link is still on it (:func:`rejoin`: a restart in
        lock-step, or a quick one); otherwise it blends in over at least twice the time the
        fade had run: the amplitude grows back at half the rate it decayed, which the drive
        does at antiresonance with no extra torque (over 1 s the regrowth cost up to 1.5x the
        steady peak).
        """
        current, ramp, fade = self.piece, command.ramp, self.fade
        t0, target = command.reference(now, self.derivatives)
        self.description = command.kind
        self.reentry = self.rejoined = None
        if fade is not None and t0 < now:
            # at the start's own state, from the motion measured (a fitted tone of a motion
            # of several tones has another jerk); later, from the reference tracked since
            measured = fade[0] == now
            motion = self.start_motion if measured else self.derivatives(now)
            if self._rejoin(motion, target, now, math.inf if measured else REJOIN_JERK):
                self.rejoined = self.piece
                return t0
            ramp = max(ramp, 2.0 * (min(now, fade[1]) - fade[0]))
        self.piece = Blend(current, target, max(t0, now), ramp)
        self.target, self.fade = target, None
        return t0

    def commanded(self, t):
        """
        Return the commanded motion's q..q^(4) at ``t``.

        That is the tracked reference, except during a re-entry, whose transient out of the
        measured motion is the controller's own and not part of what was commanded (the tone
        estimator and the preview see the trajectory itself).
        """
        tracked = self.derivatives(t)
        if self.reentry is None or t >= self.reentry[0]:
            self.reentry = None
            return tracked
        return self.reentry[1].derivatives(t)

    def commanded_piece(self):
        """Return the piece whose future is the commanded motion (see :meth:`commanded`)."""
        return self.reentry[1] if self.reentry is not None else self.piece

    def derivatives(self, t):
        """Return q_l,d..q_l,d^(4) at ``t``, dropping finished blends."""
        while isinstance(self.piece, Blend) and self.piece.finished(t):
            self.piece = self.piece.new
        # asked more than once per step; a piece never changes (a command makes a new one)
        last_t, last_piece, value = self.last
        if t != last_t or last_piece is not self.piece:
            value = self.piece.derivatives(t)
            self.last = (t, self.piece, value)
        return value
