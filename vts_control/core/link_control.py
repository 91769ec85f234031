"""
The link controller: flatness feed-forward (5), (6) plus feedback that sees states, not noise.

``mode: observer`` (default), per state stamped t (time steps from the stamps):

1. K_s = G I_t / q_s (11) from the bearing; the observer (:mod:`vts_control.core.observer`,
   Kalman gain scheduled with K_s) predicts to t with the commands as the plant saw them
   and corrects with the encoders; a gap longer than ``gap_limit`` re-initialises it from
   the measurement (``reentered``; the torque of that step is the feed-forward of the
   measured motion, and the feedback fades in over ``ENGAGE_TIME``, so there is no bump).
   After a gap up to ``bridge_limit`` it keeps its disturbance estimates and the tones
   their corrections (both are the plant's, not the gap's), and the reference re-enters
   from :meth:`LinkController.entry_motion` (after a longer gap, up to ``span_limit``,
   with velocities spanned across it, :mod:`vts_control.core.gap_span`);
2. the state is predicted to t + d, when this command acts (d = ``delay``);
3. feed-forward of the reference at t + d (eqs. (5), (6), K_s(t) and its rate) with the
   adapted tone correction (:mod:`vts_control.core.harmonic_feedforward`); state feedback
   placed on the sampled loop (:mod:`vts_control.core.loop_design`);
4. while the drive stands still, the spring torque is held partly by its static friction
   (:mod:`vts_control.core.friction_hold`); saturation at ``torque_limit``.

``mode: classic`` is the first controller (:mod:`vts_control.core.classic_control`).
:meth:`LinkController.hold` is the damped hold for faults (:mod:`vts_control.core.damped_hold`).
Every gain change is checked on the sampled, delayed loop (:mod:`vts_control.core.gain_check`).
"""

import math
from typing import NamedTuple

from vts_control.core.classic_control import ClassicLaw
from vts_control.core.damped_hold import DampedHold
from vts_control.core.feed_forward import feed_forward
from vts_control.core.friction_hold import held_torque, stillness
from vts_control.core.gain_check import validate_gains
from vts_control.core.gains import GAIN_SPEC, LinkControlGains  # noqa: F401  (the node's import)
from vts_control.core.gap_span import SPAN_LIMIT, spanned_velocities
from vts_control.core.harmonic_feedforward import HarmonicFeedForward
from vts_control.core.measurement import Measurement  # noqa: F401  (one definition)
from vts_control.core.motion_estimate import link_motion_estimate
from vts_control.core.observer import JointObserver

#: after a (re)start of the observer the feedback fades in over this time (s): its first
#: velocities are the driver's noisy differences, the feed-forward carries the motion
ENGAGE_TIME = 0.1


class ControlOutput(NamedTuple):
    """One step of the controller: torque (N*m) and its parts, for ``~/state``."""

    torque: float
    feed_forward: float
    feedback: float
    saturated: bool
    tracking_error: float
    stiffness: float
    reentered: bool = False       # the observer was re-initialised after a gap


def _usable(measured):
    # a sum of floats is finite only if every term is (and nothing overflows)
    return math.isfinite(math.fsum(measured)) and measured.bearing > 0.0


class LinkController:
    """The control laws of the module docstring for one model, rod, gain set and delay."""

    def __init__(self, model, rod, gains=LinkControlGains(), delay=1e-3, schedule=None,
                 checked=False):
        """Validate the gains on the delayed loop (unless ``checked``: :meth:`set_gains`)."""
        self.model, self.rod, self.delay = model, rod, float(delay)
        self.span_limit = SPAN_LIMIT       # s: the longest gap :meth:`entry_motion` spans
        self.gains = self.tones = None
        self.observer = JointObserver(model, gains.sample_period)
        self.set_gains(gains, schedule, checked)
        self.reset()

    def set_gains(self, gains, schedule=None, checked=False):
        """
        Use new gains, refused (UnstableGainsError) if the sampled loop is unstable anywhere.

        ``checked``: ``schedule`` is what :func:`~vts_control.core.gain_check.validate_gains`
        returned for these gains (None for ``classic``; the node runs that check off the
        control path in real time, :mod:`vts_control.nodes.gain_updates`); else the check
        runs here (tens of ms). The tones carry over; a change of ``mode`` starts the new
        law afresh.
        """
        if not checked:
            schedule = validate_gains(self.model, self.rod, gains, self.delay, self.gains)
        if self.gains is not None and gains.mode != self.gains.mode:
            self.observer.clear()
        frequencies = self.tones.frequencies() if self.tones else []
        self.gains, self.schedule, self.scheduled = gains, schedule, (None, None)
        self.classic = ClassicLaw(self.model, gains)
        self.fault_hold = DampedHold(self.model, self.rod, gains)
        self.tones = HarmonicFeedForward(self.model, gains)
        self.tones.set_frequencies(frequencies, self.observer.time)

    def reset(self):
        """Forget every state: the next command starts afresh (observer, tones, filters)."""
        self.observer.clear()
        self.tones.reset()
        self.classic.reset()
        self.fault_hold.release()
        self.time, self.last, self.engaged = None, None, None

    def set_harmonics(self, frequencies):
        """Adapt the feed-forward at these frequencies (Hz): the command's or the estimate's."""
        self.tones.set_frequencies(frequencies, self.observer.time)

    def command(self, t, reference, measured):
        """Return the :class:`ControlOutput` for the state stamped ``t`` (see the module doc)."""
        if not _usable(measured) or (self.time is not None and t <= self.time):
            return self.last or ControlOutput(0.0, 0.0, 0.0, False, 0.0, math.nan)
        g, m = self.gains, self.model
        stiffness = self.rod.torsional_rigidity / measured.bearing
        rate = -stiffness * measured.bearing_velocity / measured.bearing
        dt = g.sample_period if self.time is None else t - self.time
        gap = self.time is not None and dt > g.gap_limit + 1e-9     # (stamps in float s)
        bridged = gap and dt <= g.bridge_limit + 1e-9
        self.fault_hold.release()
        if g.mode == 'classic':
            if gap:
                self.classic.reset()
            ff = feed_forward(reference(t), stiffness, rate, m, g.link_friction_smoothing,
                              g.drive_friction_smoothing)
            torque = self.classic.torque(dt, ff, measured, stiffness)
            error = ff.link[0] - measured.link
        else:
            ff, torque, error = self._observer_law(t, dt, gap, bridged, reference, measured,
                                                   stiffness, rate)
        saturated = abs(torque) > g.torque_limit
        if saturated:
            torque = math.copysign(g.torque_limit, torque)
        if not math.isfinite(torque):
            return self.last or ControlOutput(0.0, 0.0, 0.0, False, 0.0, stiffness)
        if g.mode == 'observer':
            self.observer.push(t + self.delay, torque)
        self.time = t
        self.last = ControlOutput(torque, ff.torque, torque - ff.torque, saturated, error,
                                  stiffness, gap)
        return self.last

    def entry_motion(self, t, measured):
        """
        Return the link's (q, qdot, qdd, q3, q4) at ``t`` to re-enter the reference from.

        After a gap up to ``bridge_limit`` the velocities are the observer's, bridged over
        the gap with the commands that stayed in force and corrected with this state; the
        encoders' one-state difference is off by up to a count per period, which a rejoined
        reference carries through its fade (after 20-30 ms gaps 0.1-0.35 deg of tracking
        error, ``bench/bench_restarts.py``). After a longer gap, up to ``span_limit``, they
        span it from the observer's last state to this one's positions
        (:mod:`vts_control.core.gap_span`). Else, and for the positions, the measurement's
        (:func:`link_motion_estimate`).
        """
        return link_motion_estimate(self._across_gap(t, measured), self.model, self.rod)

    def _across_gap(self, t, measured):
        """Return ``measured`` with the velocities :meth:`entry_motion` takes after a gap."""
        obs = self.observer
        if self.gains.mode == 'observer' and obs.started and _usable(measured) and obs.time < t:
            stiffness = self.rod.torsional_rigidity / measured.bearing
            if t <= obs.time + self.gains.bridge_limit + 1e-9:
                state = obs.corrected(t, measured, stiffness,
                                      self.schedule.at(stiffness)[1])[0]
                return measured._replace(link_velocity=state[1], drive_velocity=state[3])
            if t <= obs.time + self.span_limit + 1e-9:
                link, drive = spanned_velocities(obs.state, t - obs.time, measured, stiffness,
                                                 self.model)
                return measured._replace(link_velocity=link, drive_velocity=drive)
        return measured

    def _observer_law(self, t, dt, gap, bridged, reference, measured, stiffness, rate):
        g, m, obs = self.gains, self.model, self.observer
        if self.scheduled[0] != stiffness:            # the bearing moved: interpolate anew
            self.scheduled = (stiffness, self.schedule.at(stiffness))
        feedback, gain = self.scheduled[1]
        if gap or not obs.started:
            measured = self._across_gap(t, measured)    # as the reference re-enters
            if bridged and obs.started:
                obs.start(t, measured, measured.drive_torque, obs.state[4:])
            else:
                obs.start(t, measured, measured.drive_torque)
                self.tones.reset(t)
            self.engaged = t
            motion = link_motion_estimate(measured, m, self.rod)
            desired = motion             # this step tracks what it sees: no bump
        else:
            obs.update(t, measured, stiffness, gain)
            desired = reference(t + self.delay)
        x = obs.predict(self.delay, stiffness)
        self.tones.schedule(stiffness, feedback, most=1)
        error = desired[0] - x[0]
        self.tones.step(dt, t, error, not gap and self.last is not None
                        and not self.last.saturated)
        ff = feed_forward(desired, stiffness, rate, m, g.link_friction_smoothing,
                          g.drive_friction_smoothing, self.tones.correction())
        u = min(1.0, (t - self.engaged) / ENGAGE_TIME)
        torque = ff.torque + u * u * (3.0 - 2.0 * u) * (
            feedback[0] * (ff.link[0] - x[0]) + feedback[1] * (ff.link[1] - x[1])
            + feedback[2] * (ff.drive - x[2]) + feedback[3] * (ff.drive_velocity - x[3]))
        torque = held_torque(torque, stiffness * (x[2] - x[0]), m.drive_coulomb_friction,
                             g.friction_hold, stillness(ff.drive_velocity, x[3], g.hold_speed))
        return ff, torque, error

    def hold(self, t, measured):
        """
        Command the safe damped hold for faults: the drive holds still, the link is damped.

        Tones are dropped; the observer keeps the commands, so a short hold is bridged and a
        long one re-initialises it at the next :meth:`command` (``reentered``).
        """
        torque, saturated = self.fault_hold.torque(measured)
        self.tones.reset(t)
        obs = self.observer
        if obs.started and t - obs.time <= self.gains.gap_limit:
            obs.push(t + self.delay, torque)
        else:
            obs.clear()
        stiffness = (self.rod.torsional_rigidity / measured.bearing if _usable(measured)
                     else math.nan)
        self.last = ControlOutput(torque, 0.0, torque, saturated, 0.0, stiffness)
        return self.last
