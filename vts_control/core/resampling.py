"""
Stamped samples onto a uniform grid: the estimators' input at any state rate (issue 10).

States arrive with their stamps at ~1 kHz, but not every period: in real time some are
lost (bursts and single drops), some come late and in bursts, stamps jitter. Counting
samples as equally spaced turns every lost state into a too-short period and biases every
frequency upward. Here each sample keeps its stamp and the grid ``t_0 + k / rate`` is filled
by linear interpolation between the stamped samples that bracket each grid time; t_0 is the
first sample's stamp, so runs repeat, and samples that come at the grid's own rate land on
it exactly whatever the phase of their stamps. The error of the interpolation is at most
``A w^2 h^2 / 8`` for a tone A sin(w t) and a gap h (2e-4 rad for 7 deg at 2 Hz and a
10 ms gap), local to the gap.

A gap longer than ``max_gap`` is not bridged: the grid restarts after it (status ``gap``).
Out-of-order or repeated stamps and non-finite values are dropped and counted.
"""

import math

import numpy as np

from vts_control.core.errors import ParameterError


class StampedResampler:
    """Ring buffer of the last ``capacity`` grid samples at ``rate`` Hz from stamped input."""

    def __init__(self, rate, capacity, max_gap=0.1, on_sample=None):
        """``on_sample(t, q)`` (optional) is called for every new grid sample."""
        if not (math.isfinite(rate) and rate > 0.0):
            raise ParameterError('rate', rate, 'must be finite and > 0 Hz')
        if not (math.isfinite(max_gap) and max_gap > 1.0 / rate):
            raise ParameterError('max_gap', max_gap, f'must be finite and > 1 / rate = '
                                 f'{1.0 / rate:g} s')
        self.rate, self.capacity, self.max_gap = float(rate), int(capacity), float(max_gap)
        self.on_sample = on_sample
        # each value is written twice, so the newest n are always one contiguous slice
        self.buffer = np.zeros(2 * self.capacity)
        self.dropped = {'non_finite': 0, 'out_of_order': 0}
        self.gaps = 0
        self.reset()

    def reset(self):
        """Forget every sample (the next one starts a new grid)."""
        self.count = 0            # grid samples written since the (re)start
        self.head = 0             # next write position
        self.last = None          # (t, q) of the newest stamped sample
        self.origin = 0.0         # t_0 of the grid t_0 + k / rate
        self.next_index = None    # grid index k of the next grid time

    @property
    def size(self):
        """Return the number of grid samples held (at most ``capacity``)."""
        return min(self.count, self.capacity)

    @property
    def newest_time(self):
        """Grid time (s) of the newest grid sample, or NaN before the first."""
        return self.origin + (self.next_index - 1) / self.rate if self.count else math.nan

    def push(self, t, q):
        """Add one stamped sample ``q`` at ``t`` (s); return the number of grid samples added."""
        t, q = float(t), float(q)
        if not (math.isfinite(t) and math.isfinite(q)):
            self.dropped['non_finite'] += 1
            return 0
        if self.last is None:
            self.last, self.origin, self.next_index = (t, q), t, 0
            return self._emit_until(t, q, q, t)
        t0, q0 = self.last
        if t <= t0:
            self.dropped['out_of_order'] += 1
            return 0
        if t - t0 > self.max_gap:
            self.gaps += 1
            self.reset()
            return self.push(t, q)
        self.last = (t, q)
        return self._emit_until(t0, q0, q, t)

    def _emit_until(self, t0, q0, q1, t1):
        added = 0
        rate, span, origin = self.rate, t1 - t0, self.origin
        while origin + self.next_index / rate <= t1 + 1e-9:
            grid_time = origin + self.next_index / rate
            value = q1 if span <= 0.0 else q0 + (q1 - q0) * (grid_time - t0) / span
            self.buffer[self.head] = self.buffer[self.head + self.capacity] = value
            self.head = (self.head + 1) % self.capacity
            self.count += 1
            self.next_index += 1
            added += 1
            if self.on_sample is not None:
                self.on_sample(grid_time, value)
        return added

    def window(self, count):
        """Return (times s, values) of the newest ``count`` grid samples (fewer if not held)."""
        count = min(int(count), self.size)
        end = self.head + self.capacity
        values = self.buffer[end - count:end]
        times = self.origin + (self.next_index - count + np.arange(count)) / self.rate
        return times, values
