"""
The stiffness controller's core: tones or a preview -> K_s,d schedule -> bearing PID (Fig. 5).

One :class:`StiffnessScheduler` per actuator. Each tone estimate proposes the target of
eq. (2) (or the loss-aware one) via :func:`~vts_control.core.stiffness_control.
stiffness_target`; the :class:`~vts_control.core.move_cost.MovePolicy` lets it replace the
committed target only if the move pays (no wander). A preview
(:class:`~vts_control.core.preview.PlannedReference`) schedules each coming tone's target
to start early by the bearing's travel time (its setpoint profile, :func:`~vts_control.core.
stiffness_control.profile_time`, + ``settle_time``), so that
the bearing arrives when the tone takes over (``advance`` s earlier if asked); while a plan
covers the present (its blend and two periods after, or its points), estimates are not
used. A refused preview changes nothing (the last good target holds). Every state:
:meth:`command` gives the bearing force of the PID toward the committed target.
"""

from dataclasses import dataclass
import math
import re
from typing import NamedTuple, Optional

from vts_control.core.calibration import RodMap
from vts_control.core.move_cost import Decision, MovePolicy, NominalBearingAxis
from vts_control.core.parameters import ParameterSpec, validate_fields
from vts_control.core.preview import PreviewLimits, Takeover, takeovers
from vts_control.core.rod import rod_push
from vts_control.core.stiffness_control import (BearingPid, PidGains, profile_time,
                                                stiffness_target)

#: a number in a decision's reason
NUMBER = re.compile(r'[-+]?\d+(?:\.\d*)?(?:e[-+]?\d+)?')

SCHEDULE_SPEC = {
    'settle_time': ParameterSpec(
        0.08, 's', 0.0, 10.0, 'bearing time from the end of the setpoint ramp to within 2 %'),
    'min_confidence': ParameterSpec(
        0.5, '1', 0.0, 1.0, 'ignore tone estimates explaining less of the signal'),
    'advance': ParameterSpec(
        0.0, 's', 0.0, 10.0, 'arrive this long before a coming tone takes over'),
}


#: The bearing PID of the scheduler: a time-optimal setpoint profile (6 m/s^2, 0.4 m/s)
#: with the axis' inertia and friction fed forward (no lag behind the ramp, no overshoot).
#: Its force acts late in real time (a 5 ms command period, the command's latency): at the
#: end of the speed-up the bearing gains about a * delay over the profile's speed. With
#: 10 m/s^2 a 55 mm move peaked at 0.63 m/s beside a CPU hog and the supervisor's 0.6 m/s
#: limit faulted the bearing (0.51-0.53 m/s in calm real time, 0.43 in lock-step); with 6,
#: offline with the same delays, 0.48 m/s, the move 0.02-0.05 s longer.
#: The rod's push (:func:`~vts_control.core.rod.rod_push`, 97 N at 10 deg and 3 Hz on the
#: loss-aware 194.8 N*m/rad) is fed forward beyond what static friction holds: without it
#: the bearing gave under the push at twice the motion's frequency, and the loss-aware mode
#: saved 1.74x electrical energy against eq. (2) in the lock-step graph (1.87x with it; the
#: inverse dynamics 1.83x).
BEARING_GAINS = PidGains(acceleration_limit=6.0, velocity_feed_forward=True,
                         mass=NominalBearingAxis().equivalent_mass,
                         viscous=NominalBearingAxis().viscous_friction,
                         coulomb=NominalBearingAxis().coulomb_friction, push_feed_forward=1.0)


@dataclass(frozen=True)
class ScheduleSettings:
    """Settings of the scheduler (see :data:`SCHEDULE_SPEC`)."""

    settle_time: float = SCHEDULE_SPEC['settle_time'].default
    min_confidence: float = SCHEDULE_SPEC['min_confidence'].default
    advance: float = SCHEDULE_SPEC['advance'].default

    def __post_init__(self):
        """Validate against :data:`SCHEDULE_SPEC`."""
        validate_fields(self, SCHEDULE_SPEC)


class Scheduled(NamedTuple):
    """A target to commit at ``start`` (s) so that the bearing arrives at ``arrival`` (s)."""

    start: float
    arrival: float
    target: object       # StiffnessTarget
    tone: object         # Tone


class StiffnessScheduler:
    """Committed target, pending preview moves and the bearing PID (module docstring)."""

    def __init__(self, model, rod, mode='antiresonance', calibration=None, policy=None,
                 gains=BEARING_GAINS, period=1e-3, settings=ScheduleSettings(),
                 limits=PreviewLimits()):
        """Nothing committed: the bearing holds where it is until a target pays."""
        self.model, self.rod, self.mode, self.calibration = model, rod, mode, calibration
        self.map = RodMap(rod, calibration)     # one length <-> stiffness map for all
        self.policy = policy or MovePolicy(model, rod, mode=mode)
        self.policy.length_of = self.map.length
        self.pid = BearingPid(gains, period)
        self.set_gains(gains)
        self.settings, self.limits = settings, limits
        self.target = None          # the committed StiffnessTarget
        self.tone = None            # the tone it was chosen for
        self.pending = []           # Scheduled moves of the last preview
        self.plan_until = -math.inf
        self.position = None        # last measured bearing position (m)
        self.hold = None            # the position held until a target is committed
        self.decision = None        # the last Decision, for ~/status
        self.said = set()           # what :meth:`news` has told

    def current_stiffness(self):
        """K_s,d now: the committed target's, or the measured position's (N*m/rad)."""
        if self.target is not None:
            return self.target.stiffness
        if self.hold is None:
            return math.nan
        return self.map.stiffness(self.hold)

    def release(self):
        """Commit nothing (a reset): hold the next measured position until a target pays."""
        self.target = self.tone = self.position = None
        self.pending, self.plan_until = [], -math.inf

    def set_gains(self, gains):
        """Use new PID gains (:class:`PidGains`); the move cost follows their setpoint profile."""
        self.pid.gains = gains
        self.policy.rate_limit = gains.rate_limit
        self.policy.acceleration_limit = gains.acceleration_limit

    def target_for(self, tone):
        """Return the :class:`StiffnessTarget` of a tone in this scheduler's mode."""
        return stiffness_target(tone, self.model, self.rod, self.mode, self.calibration)

    def on_estimate(self, estimate, now):
        """Consider a tone estimate at ``now`` (s); return the Decision, or None (held)."""
        if now < self.plan_until or estimate.tone is None or (
                estimate.confidence < self.settings.min_confidence):
            return None
        if estimate.next_tone is not None and math.isfinite(estimate.next_time):
            # a blend the tracker follows: its coming tone, arriving when it takes over
            self.schedule([Takeover(estimate.next_time, estimate.next_tone)], now)
            return self.decision
        tone = estimate.tone
        target = self.target_for(tone)
        sigma = estimate.frequency_sigma if math.isfinite(estimate.frequency_sigma) else 0.0
        # dK/df of eq. (2): 8 pi^2 I_l f
        stiffness_sigma = 8.0 * math.pi ** 2 * self.model.link_inertia * tone.frequency * sigma
        return self.propose(tone, target, stiffness_sigma)

    def propose(self, tone, target, stiffness_sigma=0.0):
        """Commit ``target`` if the move from the present target pays; return the Decision."""
        current = self.current_stiffness()
        if not math.isfinite(current):
            return None
        decision = self.policy.decide(tone, current, target.stiffness, stiffness_sigma)
        self.decision = decision
        if decision.move:
            self.target, self.tone = target, tone
        return decision

    def on_preview(self, plan, now):
        """
        Schedule the plan's coming tones (raises PreviewError, changing nothing).

        Return the list of :class:`Scheduled` moves.
        """
        found = takeovers(plan, self.tone, self.limits)
        # the plan governs through its blend (estimates would chase it) and, for points,
        # its horizon; after that the tracker agrees with it and takes over again
        if plan.tones:
            slowest = min(frequency for frequency, _ in plan.tones)
            self.plan_until = plan.start + plan.ramp + 2.0 / slowest
        else:
            self.plan_until = float(plan.times[-1])
        return self.schedule(found, now)

    def schedule(self, found, now):
        """Replace the pending moves by those of ``found`` (Takeover list); return them."""
        pending, stiffness = [], self.current_stiffness()
        rate, acceleration = self.pid.gains.rate_limit, self.pid.gains.acceleration_limit
        for takeover in found:
            if takeover.tone is None:
                continue
            target = self.target_for(takeover.tone)
            if not math.isfinite(stiffness):
                continue
            self.decision = self.policy.decide(takeover.tone, stiffness, target.stiffness)
            if not self.decision.move:
                continue
            travel = profile_time(self.map.length(stiffness)
                                  - target.bearing_position, rate, acceleration)
            arrival = takeover.time - self.settings.advance
            start = arrival - travel - self.settings.settle_time
            pending.append(Scheduled(max(start, now), arrival, target, takeover.tone))
            stiffness = target.stiffness
        self.pending = pending
        return pending

    def setpoint(self, now):
        """Return the bearing position wanted at ``now`` (m); due pending moves commit."""
        while self.pending and self.pending[0].start <= now:
            move = self.pending.pop(0)
            self.target, self.tone = move.target, move.tone
        if self.target is None:
            return self.hold
        return self.target.bearing_position

    def command(self, now, position, dt=None, twist=0.0):
        """
        Return (force N, saturated) for the measured bearing ``position`` (m) at ``now``.

        ``twist``: the measured q_a - q_l (rad), whose push on the bearing is fed forward.
        """
        if self.position is None:
            self.pid.reset(position)
            self.hold = position
        self.position = position
        return self.pid.update(self.setpoint(now), position, dt, self.push(position, twist))

    def push(self, position, twist):
        """Return the rod's force (N) on the bearing at ``position`` (m) for ``twist`` (rad)."""
        return rod_push(self.map.rigidity, twist, position)

    def news(self) -> Optional[str]:
        """
        One line on the last decision if it has not been told yet (for ``~/status``), or None.

        A move is told once by its figures, until another move is told (during a blend the
        same coming move is planned again at every estimate, 10 a second); any other kind of
        decision once after each move told, by its reason without the figures.
        """
        decision: Optional[Decision] = self.decision
        if decision is None:
            return None
        told = decision.reason if decision.move else NUMBER.sub('#', decision.reason)
        if told in self.said:
            return None
        self.said = {told} | (set() if decision.move else self.said)
        return decision.reason
