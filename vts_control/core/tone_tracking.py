"""
Dominant-tone trackers on stamped input (issues 10 and 13): settings, the shared base.

Every tracker takes ``(t, q)`` samples of q_l,d with their stamps, at any rate, through a
:class:`~vts_control.core.resampling.StampedResampler` onto a uniform grid (so a lost state
is a longer interval, not a bias), and gives a
:class:`~vts_control.core.tone_estimation.ToneEstimate` every ``update_period`` s of stamps.
The status code of an estimate is reported once per change (``changed``), so a node logs
"not enough data" once, not at every update.

Methods (:func:`vts_control.core.tone_trackers.make_tracker`): ``multires`` (the
multi-resolution fit, default), ``window`` (the first release's fixed window), ``notch``
(adaptive oscillator), ``kalman`` (extended Kalman frequency tracker).
"""

from dataclasses import dataclass, replace
import math

from vts_control.core.errors import ParameterError
from vts_control.core.parameters import ParameterSpec, validate_fields
from vts_control.core.resampling import StampedResampler
from vts_control.core.tone_estimation import NOT_ENOUGH_DATA, ToneEstimate, ToneEstimator

TRACKER_SPEC = {
    'rate': ParameterSpec(200.0, 'Hz', 10.0, 5000.0, 'grid the stamped samples are resampled to'),
    'long_window': ParameterSpec(
        4.0, 's', 0.5, 60.0, 'window that finds the tones (resolves close tones); the '
        'whole window of the window method'),
    'periods': ParameterSpec(2.0, '1', 0.5, 20.0,
                             'multires: fit window in periods of the dominant tone'),
    'min_window': ParameterSpec(0.4, 's', 0.05, 60.0, 'multires: shortest fit window'),
    'resolution': ParameterSpec(
        0.6, '1', 0.1, 5.0, 'multires: fit window >= resolution / spacing of two tones'),
    'update_period': ParameterSpec(0.05, 's', 1e-3, 10.0, 'an estimate every ... s of stamps'),
    'min_frequency': ParameterSpec(0.2, 'Hz', 0.01, 100.0, 'lowest tone searched'),
    'max_frequency': ParameterSpec(20.0, 'Hz', 0.02, 500.0, 'highest tone searched'),
    'hysteresis': ParameterSpec(
        0.2, '1', 0.0, 10.0, 'keep the dominant tone until another has 1 + h its power'),
    'max_tones': ParameterSpec(4.0, '1', 1.0, 8.0, 'tones fitted jointly at most'),
    'prune': ParameterSpec(0.02, '1', 0.0, 0.5,
                           'multires: drop tones below this share of the strongest amplitude'),
    'max_gap': ParameterSpec(0.1, 's', 1e-3, 10.0,
                             'a longer gap between stamps restarts the window'),
    'detection': ParameterSpec(
        0.003, '1', 1e-6, 1.0, 'multires: a prediction error of this share of the dominant '
        'amplitude starts following a blend'),
    'blend_ramp': ParameterSpec(
        1.0, 's', 0.05, 60.0, 'multires: first guess of a blend ramp (the link controller ramp)'),
    'min_ramp': ParameterSpec(0.02, 's', 0.001, 60.0, 'multires: shortest blend ramp fitted'),
    'max_ramp': ParameterSpec(2.0, 's', 0.01, 60.0, 'multires: longest blend ramp fitted'),
    'lock_time': ParameterSpec(1.2, 's', 0.05, 60.0,
                               'notch, kalman: time constant of the frequency adaptation'),
}


@dataclass(frozen=True)
class TrackerSettings:
    """Settings of the stamped trackers (see :data:`TRACKER_SPEC`)."""

    rate: float = TRACKER_SPEC['rate'].default
    long_window: float = TRACKER_SPEC['long_window'].default
    periods: float = TRACKER_SPEC['periods'].default
    min_window: float = TRACKER_SPEC['min_window'].default
    resolution: float = TRACKER_SPEC['resolution'].default
    update_period: float = TRACKER_SPEC['update_period'].default
    min_frequency: float = TRACKER_SPEC['min_frequency'].default
    max_frequency: float = TRACKER_SPEC['max_frequency'].default
    hysteresis: float = TRACKER_SPEC['hysteresis'].default
    max_tones: float = TRACKER_SPEC['max_tones'].default
    prune: float = TRACKER_SPEC['prune'].default
    max_gap: float = TRACKER_SPEC['max_gap'].default
    detection: float = TRACKER_SPEC['detection'].default
    blend_ramp: float = TRACKER_SPEC['blend_ramp'].default
    min_ramp: float = TRACKER_SPEC['min_ramp'].default
    max_ramp: float = TRACKER_SPEC['max_ramp'].default
    lock_time: float = TRACKER_SPEC['lock_time'].default

    def __post_init__(self):
        """Validate against :data:`TRACKER_SPEC`, the band's order and the grid's gap."""
        validate_fields(self, TRACKER_SPEC)
        if not self.max_gap > 1.0 / self.rate:      # else every grid step is a gap
            raise ParameterError('max_gap', self.max_gap,
                                 f'must be above 1 / rate = {1.0 / self.rate:g} s')
        if not self.max_frequency < 0.5 * self.rate:       # Nyquist of the grid
            raise ParameterError('max_frequency', self.max_frequency,
                                 f'must be below rate / 2 = {0.5 * self.rate:g} Hz')
        for low, high, unit in (('min_frequency', 'max_frequency', 'Hz'),
                                ('min_ramp', 'max_ramp', 's')):
            if getattr(self, low) >= getattr(self, high):
                raise ParameterError(low, getattr(self, low),
                                     f'must be below {high} = {getattr(self, high):g} {unit}')

    @property
    def band(self):
        """(min_frequency, max_frequency) in Hz."""
        return (self.min_frequency, self.max_frequency)

    def samples(self, seconds):
        """Return the number of grid samples in ``seconds``."""
        return int(round(seconds * self.rate))


class StampedTracker:
    """Base: stamped input, the update schedule and the once-per-change status."""

    def __init__(self, settings=TrackerSettings()):
        """Start empty."""
        self.settings = settings
        self.resampler = StampedResampler(settings.rate, settings.samples(settings.long_window),
                                          settings.max_gap, self.on_grid_sample)
        self.next_update = None
        self.code = None
        self.last = None

    def on_grid_sample(self, t, q):
        """Take one new grid sample (t s, q rad): the hook of the recursive trackers."""

    def push(self, t, q):
        """Add one stamped sample (t s, q rad)."""
        self.resampler.push(t, q)

    def step(self, t, q):
        """Add a sample; return an estimate when one is due (each ``update_period``), or None."""
        self.push(t, q)
        now = self.resampler.newest_time
        if not math.isfinite(now):
            return None
        if self.next_update is None or now >= self.next_update - 1e-9:
            period = self.settings.update_period
            self.next_update = (math.floor(now / period + 1e-9) + 1) * period
            return self.estimate()
        return None

    def estimate(self):
        """Return the current :class:`ToneEstimate`, ``changed`` set on a new status code."""
        estimate = self.compute()
        changed = estimate.code != self.code
        self.code = estimate.code
        self.last = replace(estimate, changed=changed, time=self.resampler.newest_time)
        return self.last

    def compute(self):
        """Return the estimate of the data held (the method's part)."""
        raise NotImplementedError

    def not_enough_data(self, have, need):
        """Return the estimate while the window fills: ``have`` of ``need`` seconds."""
        return ToneEstimate(None, 0.0, f'not enough data: {have:.2f} of {need:.2f} s',
                            NOT_ENOUGH_DATA)


class WindowTracker(StampedTracker):
    """The first release's estimator (fixed ``long_window``) on the resampled grid."""

    def __init__(self, settings=TrackerSettings()):
        """Wrap a :class:`~vts_control.core.tone_estimation.ToneEstimator`."""
        super().__init__(settings)
        self.estimator = ToneEstimator(settings.rate, settings.samples(settings.long_window),
                                       settings.min_frequency, settings.max_frequency,
                                       settings.hysteresis, int(settings.max_tones))

    def compute(self):
        """Estimate over the whole window once it is full."""
        need = self.estimator.window
        if self.resampler.size < need:
            return self.not_enough_data(self.resampler.size / self.settings.rate,
                                        need / self.settings.rate)
        return self.estimator.estimate(self.resampler.window(need)[1])
