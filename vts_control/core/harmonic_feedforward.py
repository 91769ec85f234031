"""
Adaptive feed-forward of the dominant tone(s): exact tracking of periodic motion, low gains.

For each given frequency w the controller adds ``dh(t) = Re(C exp(j phi(t)))`` to the spring
torque h the link needs (eq. (5); :func:`vts_control.core.feed_forward.feed_forward` carries
it into q_a,d and tau_a,d, so the feedback does not fight it). A model error of the link
(I_l, m_l, friction (3)) is such a torque at the motion's frequencies: with the closed-loop
response G(jw) from a missing link torque to the link error, the error's complex amplitude
is G (W - C), and the update

    dC/dt = rate * 2 e(t) exp(-j phi) / G(jw)

drives C to W with time constant 1 / rate (adaptive feed-forward cancellation, an internal
model of the tone). G comes from the model (:func:`tone_response`), scheduled with K_s.
A tone at 0 Hz is always adapted (``dC/dt = rate e / G(0)``): integral action against a
constant link torque, which the low-gain feedback alone leaves as an offset.
Safety: |C| <= ``harmonic_limit``; adaptation frozen for ``harmonic_freeze`` s after a
frequency changes (phases are accumulated, so the correction stays continuous); tones that
are dropped fade out; :meth:`reset` on a gap or a fault.
"""

import cmath
import math

import numpy as np

from vts_control.core.loop_design import joint_matrices

#: time constant (s) of the fade-out of a tone that is no longer given
FADE_TIME = 0.5
#: a new frequency within this relative distance continues an existing tone
MATCH = 0.05
MAX_TONES = 8
#: a fading tone below this amplitude (N*m) is dropped
DROP = 1e-4


def tone_response(model, stiffness, feedback, frequency):
    """Return G(jw): link error per unit of missing link torque, closed loop (rad/(N*m))."""
    a, b = joint_matrices(model, stiffness)
    closed = a - np.outer(b, feedback)
    push = np.array([0.0, -1.0 / model.link_inertia, 0.0, 0.0])
    response = np.linalg.solve(2j * math.pi * frequency * np.eye(4) - closed, push)
    return complex(-response[0])


class Tone:
    """One adapted tone: frequency (Hz), accumulated phase (rad), amplitude C (N*m)."""

    __slots__ = ('frequency', 'phase', 'amplitude', 'inverse', 'fading')

    def __init__(self, frequency, phase):
        """Start with no correction."""
        self.frequency, self.phase, self.amplitude = frequency, phase, 0j
        self.inverse, self.fading = None, False


class HarmonicFeedForward:
    """The adapted tones of one controller (see the module docstring)."""

    def __init__(self, model, gains):
        """No tones until :meth:`set_frequencies`."""
        self.model, self.gains = model, gains
        self.tones, self.frozen_until, self.stiffness = [], -math.inf, None
        self.offset = Tone(0.0, 0.0)
        self.stale = []              # tones whose G(jw) is of an older K_s

    def set_frequencies(self, frequencies, now):
        """Follow new frequencies (Hz): matching tones continue, others start or fade."""
        frequencies = [float(f) for f in frequencies if math.isfinite(f) and f > 0.0]
        free = [tone for tone in self.tones if not tone.fading]
        kept = []
        for f in frequencies[:MAX_TONES]:
            near = min(free, key=lambda tone: abs(tone.frequency - f), default=None)
            if near is not None and abs(near.frequency - f) <= MATCH * f:
                free.remove(near)
                if abs(near.frequency - f) > 1e-3 * f:
                    self.frozen_until = (now or 0.0) + self.gains.harmonic_freeze
                near.frequency, near.inverse = f, None
                kept.append(near)
            else:
                kept.append(Tone(f, 2.0 * math.pi * f * (now or 0.0)))
        for tone in free:
            tone.fading = True
        self.tones = kept + free + [t for t in self.tones if t.fading and t not in free]

    def frequencies(self):
        """List the adapted tone frequencies in Hz, not the fading ones."""
        return [tone.frequency for tone in self.tones if not tone.fading]

    def reset(self, now=None):
        """Drop every correction (gap, fault); adaptation waits ``harmonic_freeze`` s."""
        for tone in self.tones + [self.offset]:
            tone.amplitude = 0j
        self.tones = [tone for tone in self.tones if not tone.fading]
        if now is not None:
            self.frozen_until = now + self.gains.harmonic_freeze

    def schedule(self, stiffness, feedback, most=None):
        """
        Refresh G(jw) of the tones that are new, or all when K_s has moved by more than 1 %.

        ``most``: refresh at most that many per call (the 1 kHz loop passes 1: a new command
        then costs each state one 4x4 solve, not one per tone at once); a tone adapts once
        its G is known, a refreshed one uses its previous G meanwhile.
        """
        tones = [self.offset] + self.tones
        if self.stiffness is None or abs(stiffness / self.stiffness - 1.0) >= 0.01:
            self.stiffness, self.stale = stiffness, tones
        todo = [tone for tone in tones if tone.inverse is None]
        todo += [tone for tone in self.stale if tone.inverse is not None and tone in tones]
        for tone in todo[:most]:
            tone.inverse = 1.0 / tone_response(self.model, stiffness, feedback, tone.frequency)
        self.stale = [tone for tone in self.stale if tone not in todo[:most]]

    def step(self, dt, now, error, adapt):
        """Advance the phases by ``dt``; adapt on ``error`` (rad) at those phases if allowed."""
        g = self.gains
        adapt = adapt and now >= self.frozen_until and math.isfinite(error)
        rate = g.harmonic_rate * dt if adapt else 0.0
        fade = math.exp(-dt / FADE_TIME)
        if rate > 0.0 and self.offset.inverse is not None:
            self.offset.amplitude = self._bounded(
                self.offset.amplitude + rate * error * self.offset.inverse.real)
        for tone in self.tones:
            tone.phase = (tone.phase + 2.0 * math.pi * tone.frequency * dt) % (2.0 * math.pi)
            if tone.fading:
                tone.amplitude *= fade
            elif rate > 0.0 and tone.inverse is not None:
                tone.amplitude = self._bounded(tone.amplitude + rate * 2.0 * error * cmath.exp(
                    -1j * tone.phase) * tone.inverse)
        self.tones = [t for t in self.tones if not (t.fading and abs(t.amplitude) < DROP)]

    def _bounded(self, amplitude):
        size, limit = abs(amplitude), self.gains.harmonic_limit
        return amplitude if size <= limit else amplitude * (limit / size)

    def correction(self):
        """Return (dh, dh', dh'') at the current phases (N*m, N*m/s, N*m/s^2)."""
        h, h_dot, h_ddot = self.offset.amplitude.real, 0.0, 0.0
        for tone in self.tones:
            w = 2.0 * math.pi * tone.frequency
            cos, sin = math.cos(tone.phase), math.sin(tone.phase)
            c = tone.amplitude
            value = c.real * cos - c.imag * sin
            h += value
            h_dot -= w * (c.real * sin + c.imag * cos)
            h_ddot -= w * w * value
        return h, h_dot, h_ddot
