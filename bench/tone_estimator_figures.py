"""
Estimator-only figures of ``bench_tone_tracking.py``: accuracy, compute cost, lost states.

- Frequency error against the Cramer-Rao bound of each method's own window (one sinusoid
  of 10 deg at 1.6 Hz in white noise at 20 and 40 dB, 200 Hz): ``window`` 4 s (N = 800),
  ``multires`` two periods (N = 250), ``notch``/``kalman`` their locking time (1.2 s,
  N = 240).
- Compute cost per update (every 50 ms), amortised: the time of every ``step`` call since
  the previous update (so the per-sample work of the recursive trackers counts), on a
  1 kHz stream; for ``multires`` also the updates inside a blend (2.0 -> 1.4 Hz).
- 13 % of 1 kHz states lost (random single drops and bursts of 5-40 ms).
"""

import math
import os
import sys
import time

import numpy as np

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
sys.path.insert(0, ROOT)
sys.path.insert(0, os.path.join(ROOT, 'test', 'core'))     # the synthetic references

from tone_references import lost_states, reference  # noqa: E402
from vts_control.core.tone_estimation import ToneEstimator  # noqa: E402
from vts_control.core.tone_fit import frequency_crb  # noqa: E402
from vts_control.core.tone_trackers import make_tracker  # noqa: E402

RATE, AMPLITUDE, FREQUENCY = 200.0, math.radians(10.0), 1.6
WINDOW = {'window': 800, 'multires': 250, 'notch': 240, 'kalman': 240}


def last_estimate(tracker, times, values):
    """Feed stamped samples; return the last estimate."""
    last = None
    for t, q in zip(times, values):
        estimate = tracker.step(t, q)
        if estimate is not None:
            last = estimate
    return last


def crb_ratio(method, snr_db, trials=200):
    """(bias Hz, RMSE / sqrt(CRB of the method's window))."""
    sigma = AMPLITUDE / math.sqrt(2.0 * 10.0 ** (snr_db / 10.0))
    rng = np.random.default_rng(int(snr_db))
    times = np.arange(int(5.0 * RATE)) / RATE
    errors = []
    for _ in range(trials):
        phase = rng.uniform(-math.pi, math.pi)
        x = AMPLITUDE * np.sin(2 * math.pi * FREQUENCY * times + phase) + rng.normal(
            0.0, sigma, times.size)
        estimate = last_estimate(make_tracker(method), times, x)
        errors.append(estimate.tone.frequency - FREQUENCY if estimate.tone else math.nan)
    errors = np.array(errors)
    crb = frequency_crb(AMPLITUDE, sigma, WINDOW[method], RATE)
    return float(np.nanmean(errors)), float(np.sqrt(np.nanmean(errors ** 2)) / math.sqrt(crb))


def stream(documents, seconds):
    """Return the 1 kHz reference of the core's reference generator for timed documents."""
    return reference(documents, seconds)


def costs(method, times, values):
    """Return the amortised time (s) of each update with its code, and the CPU share."""
    tracker, spent, out = make_tracker(method), 0.0, []
    total = time.perf_counter()
    for t, q in zip(times, values):
        start = time.perf_counter()
        estimate = tracker.step(t, q)
        spent += time.perf_counter() - start
        if estimate is not None:
            out.append((spent, estimate.code))
            spent = 0.0
    share = (time.perf_counter() - total) / (times[-1] - times[0])
    return out, share


def accuracy_and_cost(methods):
    """Print section 4."""
    print(f'4. estimator: one sine {math.degrees(AMPLITUDE):g} deg at {FREQUENCY} Hz, 200 Hz; '
          'RMSE / sqrt(CRB of its own window); cost per update (every 50 ms, amortised):')
    print(f'  {"method":<10} {"N":>5} {"20 dB bias":>11} {"RMSE/vCRB":>10} {"40 dB bias":>11} '
          f'{"RMSE/vCRB":>10} {"p50 [ms]":>9} {"p99 [ms]":>9} {"CPU":>6}')
    steady = stream([(0.0, 'components: [{amplitude_deg: 10, frequency: 1.6}]')], 20.0)
    for method in methods:
        figures = [crb_ratio(method, snr) for snr in (20.0, 40.0)]
        updates, share = costs(method, *steady)
        spent = np.array([c for c, _ in updates[len(updates) // 4:]]) * 1e3
        print(f'  {method:<10} {WINDOW[method]:>5} {figures[0][0]:>+11.1e} {figures[0][1]:>10.2f}'
              f' {figures[1][0]:>+11.1e} {figures[1][1]:>10.2f} {np.percentile(spent, 50):>9.2f}'
              f' {np.percentile(spent, 99):>9.2f} {100 * share:>5.1f}%')
    blend = stream([(0.0, 'components: [{amplitude_deg: 7, frequency: 2.0}]'),
                    (8.0, 'components: [{amplitude_deg: 7, frequency: 1.4}]\nstart: 8.0')], 12.0)
    updates, share = costs('multires', *blend)
    inside = np.array([c for c, code in updates if code == 'blend']) * 1e3
    print(f'  multires inside a blend (2.0 -> 1.4 Hz): {inside.size} updates, p50 '
          f'{np.percentile(inside, 50):.2f} ms, p99 {np.percentile(inside, 99):.2f} ms, max '
          f'{inside.max():.2f} ms; {1e-3 * inside.sum():.3f} s of CPU for the blend '
          f'(target: well under 1 ms per update, or amortised)')


def dropped_states(methods, seconds=12.0):
    """Print section 5."""
    times, values = stream([(0.0, 'components: [{amplitude_deg: 7, frequency: 1.6}]')],
                           seconds)
    kept = lost_states(times.size)
    share = 1.0 - kept.size / times.size
    print(f'5. {100 * share:.1f} % of 1 kHz states lost (singles and bursts of 5-40 ms), 7 deg '
          f'at 1.6 Hz; frequency error over the last 4 s (target within 0.5 %):')
    for method in methods:
        tracker, found = make_tracker(method), []
        for k in kept:
            estimate = tracker.step(times[k], values[k])
            if estimate is not None and estimate.tone and times[k] > seconds - 4.0:
                found.append(estimate.tone.frequency / 1.6 - 1.0)
        worst = max(abs(f) for f in found) if found else math.inf
        print(f'  {method:<10} stamped input: max error {100 * worst:.3f} %'
              f' ({"met" if worst <= 0.005 else "MISSED"})')
    # the first release's node: every 5th *received* state, counted as 5 ms apart
    counted = ToneEstimator(RATE, 800).estimate(values[kept][::5][-800:])
    print(f'  first release (samples counted as equally spaced): '
          f'{counted.tone.frequency:.3f} Hz ({100 * (counted.tone.frequency / 1.6 - 1):+.1f} %)')
