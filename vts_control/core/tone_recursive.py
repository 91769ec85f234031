"""
Recursive single-tone trackers, compared with the fits in ``bench/bench_tone_tracking.py``.

Both update at every grid sample and lock within about ``lock_time`` (two periods by
default, as adaptive oscillators do); both follow *one* tone, so a dual sine pulls them
between its tones, and they follow a blend through every frequency in between.

- :class:`NotchTracker`: an adaptive notch filter in the form of a second-order generalized
  integrator with a frequency-locked loop (SOGI-FLL): the in-phase and quadrature states
  v_a, v_b of the tone, the error e = q - d - v_a drives the frequency by
  ``dw/dt = -gamma e v_b w / (v_a^2 + v_b^2)`` (normalised by the amplitude, so the locking
  time does not depend on it), and a third integrator d removes the offset.
- :class:`KalmanTracker`: an extended Kalman filter on the state (A cos th, A sin th, w, d)
  with q = A sin th + d and a random-walk frequency whose process noise scales with
  1 / ``lock_time`` (faster random walks lose the lock on these signals: measured).
"""

import math

import numpy as np

from vts_control.core.tone_estimation import OK, Tone, ToneEstimate
from vts_control.core.tone_fit import strongest_peak
from vts_control.core.tone_tracking import StampedTracker, TrackerSettings

#: SOGI damping gain (sqrt(2): the usual choice, a critically damped in-phase filter).
SOGI_GAIN = math.sqrt(2.0)


class RecursiveTracker(StampedTracker):
    """
    Base: a frequency updated at every grid sample, reported once locked.

    Acquisition: after ``lock_time`` of samples the state starts from the strongest peak
    of the samples so far (a recursive tracker started far from the tone locks slowly or
    not at all); from then on only the recursion runs.
    """

    def __init__(self, settings=TrackerSettings()):
        """Start unlocked with nothing seen."""
        super().__init__(settings)
        self.dt = 1.0 / settings.rate
        self.seen = 0.0
        self.acquired = False

    def on_grid_sample(self, t, q):
        """Acquire once enough samples are held, then advance the recursion."""
        if not self.acquired:
            if self.resampler.size < self.settings.samples(self.settings.lock_time):
                return
            frequency, _ = strongest_peak(self.resampler.window(self.resampler.size)[1],
                                          self.settings.rate, self.settings.band)
            if not math.isfinite(frequency):
                return
            self.acquired = True
            self.start(2.0 * math.pi * frequency, q)
        self.advance(q)
        self.seen += self.dt

    def omega_band(self, omega):
        """Clip an angular frequency (rad/s) to the search band."""
        low, high = self.settings.band
        return min(max(omega, 2.0 * math.pi * low), 2.0 * math.pi * high)

    def compute(self):
        """Report the tracked tone once locked: ``lock_time`` of recursion after acquisition."""
        need = self.settings.lock_time
        if self.seen < need:
            return self.not_enough_data(self.seen, need)
        frequency, amplitude, phase = self.tone()
        tone = Tone(frequency, amplitude, phase, 1.0)
        return ToneEstimate(tone, 1.0, 'ok', OK, tones=(tone,))


class NotchTracker(RecursiveTracker):
    """SOGI-FLL adaptive notch / oscillator (see the module docstring)."""

    def __init__(self, settings=TrackerSettings()):
        """Zero states; FLL gain from ``lock_time``."""
        super().__init__(settings)
        self.v_a = self.v_b = self.offset = 0.0
        self.omega = 2.0 * math.pi
        self.gamma = 3.0 / settings.lock_time

    def start(self, omega, q):
        """Start the oscillator at ``omega`` (rad/s), offset at the present sample."""
        self.omega, self.offset = omega, q

    def advance(self, q):
        """Advance the SOGI and the FLL by one grid step (semi-implicit Euler)."""
        dt, w = self.dt, self.omega
        error = q - self.offset - self.v_a
        self.v_a += dt * w * (SOGI_GAIN * error - self.v_b)
        self.v_b += dt * w * self.v_a
        self.offset += dt * w * 0.5 * error
        power = self.v_a ** 2 + self.v_b ** 2
        if power > 1e-12:
            self.omega = self.omega_band(
                w - dt * self.gamma * SOGI_GAIN * error * self.v_b * w / power)

    def tone(self):
        """Return (frequency Hz, amplitude rad, phase rad) of the oscillator."""
        return (self.omega / (2.0 * math.pi), math.hypot(self.v_a, self.v_b),
                math.atan2(self.v_a, -self.v_b))


class KalmanTracker(RecursiveTracker):
    """Extended Kalman frequency tracker (see the module docstring)."""

    def __init__(self, settings=TrackerSettings(), measurement_noise=1e-2):
        """Broad prior; process noise of the frequency from ``lock_time``."""
        super().__init__(settings)
        self.x = np.array([0.0, 0.0, 2.0 * math.pi, 0.0])
        self.p = np.diag([1.0, 1.0, 100.0, 1.0])
        # tuned in the benchmark: a random walk much faster than this loses the lock
        rate_noise = (0.01 * 2.0 * math.pi / settings.lock_time) ** 2 * self.dt
        self.q = np.diag([1e-6 * self.dt, 1e-6 * self.dt, rate_noise, 1e-8 * self.dt])
        self.r = measurement_noise ** 2

    def start(self, omega, q):
        """Start at ``omega`` (rad/s), offset at the present sample."""
        self.x = np.array([0.0, 0.0, omega, q])
        self.p = np.diag([0.01, 0.01, (0.2 * omega) ** 2, 0.01])

    def advance(self, q):
        """Predict one grid step (rotation by w dt), then correct with q."""
        c, s, w, d = self.x
        dt = self.dt
        cos, sin = math.cos(w * dt), math.sin(w * dt)
        self.x = np.array([c * cos - s * sin, s * cos + c * sin, w, d])
        f = np.array([[cos, -sin, -dt * (c * sin + s * cos), 0.0],
                      [sin, cos, dt * (c * cos - s * sin), 0.0],
                      [0.0, 0.0, 1.0, 0.0],
                      [0.0, 0.0, 0.0, 1.0]])
        p = f @ self.p @ f.T + self.q
        h = np.array([0.0, 1.0, 0.0, 1.0])
        gain = p @ h / (h @ p @ h + self.r)
        self.x = self.x + gain * (q - self.x[1] - self.x[3])
        self.x[2] = self.omega_band(self.x[2])
        self.p = p - np.outer(gain, h @ p)

    def tone(self):
        """Return (frequency Hz, amplitude rad, phase rad) of the state."""
        c, s, w, _ = self.x
        return w / (2.0 * math.pi), math.hypot(c, s), math.atan2(s, c)
