"""
Synthetic references for the tone tests and ``bench/bench_tone_tracking.py``.

The core's reference generator at 1 kHz (what the link controller tracks), and a pattern of
lost states as real time loses them.
"""

import math

import numpy as np

from vts_control.core.reference_generator import ReferenceGenerator
from vts_control.core.trajectory_commands import parse_multisine


def multisine(tones, start=None, ramp=1.0):
    """Return a multisine document: ``tones`` = ((amplitude deg, frequency Hz), ...)."""
    components = ', '.join(f'{{amplitude_deg: {a}, frequency: {f}}}' for a, f in tones)
    return f'components: [{components}]\nramp: {ramp}\n' + (
        f'start: {start}\n' if start is not None else '')


def reference(events, seconds, rate=1000.0):
    """Return (times s, q_l,d rad) of timed (time s, document) commands, from rest."""
    generator = ReferenceGenerator()
    generator.start((0.0,) * 5, 0.0)
    events = sorted(events)
    times = np.arange(int(round(seconds * rate))) / rate
    values = np.empty(times.size)
    for i, t in enumerate(times):
        while events and events[0][0] <= t + 1e-9:
            generator.apply(parse_multisine(events.pop(0)[1]), t)
        values[i] = generator.derivatives(t)[0]
    return times, values


def track(tracker, times, values, keep=None):
    """Feed stamped samples (``keep``: indices kept); return [(time, estimate)]."""
    out = []
    for i in (range(times.size) if keep is None else keep):
        estimate = tracker.step(times[i], values[i])
        if estimate is not None:
            out.append((float(times[i]), estimate))
    return out


def frequencies(estimates, start=-math.inf, end=math.inf):
    """List the dominant frequencies reported (Hz, NaN without a tone) in [start, end)."""
    return np.array([e.tone.frequency if e.tone else math.nan
                     for t, e in estimates if start <= t < end])


def lost_states(count, seed=13):
    """Return the indices kept: 5 % single drops and bursts of 5-40 ms, 13 % lost in all."""
    rng = np.random.default_rng(seed)
    lost = rng.random(count) < 0.05
    k = 0
    while k < count:
        k += int(rng.integers(150, 350))
        lost[k:k + int(rng.integers(5, 40))] = True
    return np.nonzero(~lost)[0]
