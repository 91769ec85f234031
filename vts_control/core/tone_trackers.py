"""
The stamped tone trackers by name: the ``method`` setting of the tone estimator.

``multires`` is the default (chosen in ``bench/bench_tone_tracking.py``); ``window`` is the
first release's fixed 4 s window (now on stamped input); ``notch`` and ``kalman`` are the
recursive single-tone candidates it was compared with.
"""

from vts_control.core.errors import ParameterError
from vts_control.core.tone_multires import MultiResolutionTracker
from vts_control.core.tone_recursive import KalmanTracker, NotchTracker
from vts_control.core.tone_tracking import TrackerSettings, WindowTracker

TRACKERS = {
    'multires': MultiResolutionTracker,
    'window': WindowTracker,
    'notch': NotchTracker,
    'kalman': KalmanTracker,
}
METHODS = tuple(TRACKERS)
DEFAULT_METHOD = 'multires'


def make_tracker(method=DEFAULT_METHOD, settings=TrackerSettings()):
    """Return a new tracker of ``method`` (one of :data:`METHODS`) with ``settings``."""
    try:
        return TRACKERS[method](settings)
    except KeyError:
        raise ParameterError('method', method, f'must be one of {", ".join(METHODS)}') from None
