"""
Fault injection of the simulated actuator (no rclpy): what a lossy link or a stalled peer does.

The plant runs on; only what crosses the "cable" is disturbed, as seen from the driver:

- ``drop_windows``: no state is published in these spans of sim time (a link outage, a
  stalled sim as the controllers see it);
- ``drop_burst`` = (count, every): ``count`` consecutive states of every ``every`` are lost;
- ``drop_probability``: each state is lost with this probability (seeded, so lock-step runs
  repeat exactly);
- ``nan_at``: the state at these sim times carries a NaN link position (a broken encoder read);
- ``ignore_windows``: commands of the ``ignore_axes`` answering states in these spans never
  reach the plant (a stalled controller, as the plant sees it);
- ``late_burst`` = (count, every): the commands of ``count`` of every ``every`` states take
  effect one period later than the latency model says (a late command stream).

In lock-step a dropped state is not waited for: the clock runs on with the commands in force,
so a run with faults is as deterministic as one without.
"""

from dataclasses import dataclass
import math
import random
from typing import Tuple

from vts_control.core.errors import ParameterError


@dataclass(frozen=True)
class FaultPlan:
    """The faults to inject; the defaults inject none. Times in s of sim time."""

    drop_windows: Tuple[Tuple[float, float], ...] = ()
    drop_burst: Tuple[int, int] = (0, 1)
    drop_probability: float = 0.0
    nan_at: Tuple[float, ...] = ()
    ignore_windows: Tuple[Tuple[float, float], ...] = ()
    ignore_axes: Tuple[str, ...] = ('drive', 'bearing')
    late_burst: Tuple[int, int] = (0, 1)
    seed: int = 0


def _windows(name, values):
    values = [float(v) for v in values]
    if len(values) % 2:
        raise ParameterError(name, values, 'must hold pairs [start, end, start, end, ...] s')
    pairs = tuple(zip(values[::2], values[1::2]))
    for start, end in pairs:
        if not (math.isfinite(start) and math.isfinite(end) and 0.0 <= start <= end):
            raise ParameterError(name, values, f'window [{start:g}, {end:g}] must be finite '
                                 f'with 0 <= start <= end (start = end: no window)')
    return tuple(p for p in pairs if p[1] > p[0])


def _burst(name, values):
    values = [int(v) for v in values]
    if len(values) != 2 or not 0 <= values[0] <= values[1] or values[1] < 1:
        raise ParameterError(name, values, 'must be [count, every] with 0 <= count <= every '
                             'and every >= 1 ([0, 1]: none)')
    return tuple(values)


def fault_plan(drop_windows=(0.0, 0.0), drop_burst=(0, 1), drop_probability=0.0,
               nan_at=(-1.0,), ignore_windows=(0.0, 0.0), ignore_axes=('drive', 'bearing'),
               late_burst=(0, 1), seed=0):
    """Build a validated :class:`FaultPlan` from flat parameter values (negative times: none)."""
    if not (math.isfinite(drop_probability) and 0.0 <= drop_probability < 1.0):
        raise ParameterError('faults.drop_probability', drop_probability,
                             'allowed range is [0, 1)')
    times = [float(t) for t in nan_at]
    if not all(math.isfinite(t) for t in times):
        raise ParameterError('faults.nan_at', times, 'times must be finite (negative: none)')
    unknown = [axis for axis in ignore_axes if axis not in ('drive', 'bearing')]
    if unknown:
        raise ParameterError('faults.ignore_axes', list(ignore_axes),
                             f'{unknown[0]!r} is not one of drive, bearing')
    return FaultPlan(_windows('faults.drop_windows', drop_windows),
                     _burst('faults.drop_burst', drop_burst), float(drop_probability),
                     tuple(t for t in times if t >= 0.0),
                     _windows('faults.ignore_windows', ignore_windows), tuple(ignore_axes),
                     _burst('faults.late_burst', late_burst), int(seed))


class FaultInjector:
    """Answers, step by step, which faults a plan puts on the state and the commands."""

    def __init__(self, plan, period):
        """Apply ``plan`` to a control loop of ``period`` s."""
        self.plan, self.period = plan, period
        self.random = random.Random(plan.seed)
        self.nan_steps = {int(round(t / period)) for t in plan.nan_at}
        self.dropped = 0

    def _inside(self, step, windows):
        t = step * self.period
        return any(start <= t < end for start, end in windows)

    def drops_state(self, step):
        """Tell whether the state of ``step`` is lost (call once per step, in order)."""
        plan = self.plan
        count, every = plan.drop_burst
        lost = self._inside(step, plan.drop_windows) or step % every < count
        if plan.drop_probability > 0.0:
            lost = (self.random.random() < plan.drop_probability) or lost
        self.dropped += lost
        return lost

    def poisons_state(self, step):
        """Tell whether the state of ``step`` carries a NaN link position."""
        return step in self.nan_steps

    def ignores_command(self, step, axis):
        """Tell whether the ``axis`` command answering the state of ``step`` is lost."""
        return axis in self.plan.ignore_axes and self._inside(step, self.plan.ignore_windows)

    def extra_delay(self, step):
        """Return the extra delay (s) of the commands answering ``step``."""
        count, every = self.plan.late_burst
        return self.period if step % every < count else 0.0
