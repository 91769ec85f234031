"""
The closed loop's scenario and its figures (:mod:`closed_loop` runs it).

A :class:`Scenario` is one run: the multisine, the stiffness, model mismatch, latency and the
faults (gaps, stalls, a restart); a :class:`Result` holds its figures per oscillation of the
dominant tone and the sampled series.
"""

from dataclasses import dataclass, field
import math
from typing import Callable, Optional, Tuple

from vts_sim_node.commands import WATCHDOG_TIMEOUT
from vts_sim_node.sensors import EncoderConfig

PERIOD, PHYSICS_STEP = 1e-3, 1e-4

#: states lost in bursts, as a real-time run without SCHED_FIFO lost them to its link
#: controller (6 gaps in 0.3 s, from a bag of bench_realtime): (offset s, states lost)
BURSTS = ((0.0, 16), (0.093, 6), (0.118, 5), (0.184, 28), (0.280, 6), (0.308, 15))


@dataclass
class Scenario:
    """One closed-loop run: the multisine, the stiffness, mismatch, latency and faults."""

    tones: Tuple[Tuple[float, float], ...] = ((math.radians(5.0), 1.6),)   # (rad, Hz)
    stiffness: float = 70.8
    seconds: float = 10.0
    settle: float = 5.0              # s before the figures are taken
    mismatch: float = 0.0            # plant I_l, m_l and friction scaled by 1 + mismatch
    delay: float = PERIOD            # command latency of the plant (s)
    encoders: EncoderConfig = EncoderConfig()
    ramp: float = 1.0
    gaps: Tuple[Tuple[float, int], ...] = ()          # (time s, states missed)
    stalls: Tuple[Tuple[float, int], ...] = ()        # (time s, periods stalled), see run()
    catch_up: int = 3                # states a stalled controller answers per period after
    disturbance: Optional[Callable[[float], float]] = None   # link torque (N*m) at t
    start: Tuple[float, float] = (0.0, 0.0)           # initial (q_l, v_l) of the plant
    physics_step: float = PHYSICS_STEP
    reenter: bool = True     # on ``reentered`` restart the reference as the node does
    retune: Optional[Tuple[float, float]] = None      # (time s, new K_s): the bearing moves
    restart: Optional[Tuple[float, float]] = None     # (time s, resend after s), see run()
    rejoin: bool = True      # a restart or re-entry may rejoin the trajectory (False: never)
    #: s: the drive's current is zeroed while its last command is older (the simulator's
    #: watchdog, ``watchdog.timeout``); None: a driver that holds the last command for ever
    watchdog: Optional[float] = WATCHDOG_TIMEOUT

    @property
    def fundamental(self):
        """Return the frequency (Hz) whose period every tone repeats in (0.1 Hz grid)."""
        tenths = [int(round(10 * f)) for _, f in self.tones]
        return math.gcd(*tenths) / 10.0

    @property
    def dominant(self):
        """Return the frequency (Hz) of the largest tone: energy is per its oscillation."""
        return max(self.tones)[1]


@dataclass
class Result:
    """Figures of one run (per oscillation of the dominant tone) and the sampled series."""

    mechanical: float = 0.0
    electrical: float = 0.0
    copper: float = 0.0
    residual: float = 0.0            # rms N*m of the torque after fitting 5 harmonics
    tracking: float = 0.0            # rms deg, true link vs reference after settling
    peak_torque: float = 0.0         # max |torque| after settling
    times: list = field(default_factory=list)         # per-call compute time (s)
    series: dict = field(default_factory=dict)


def burst_gaps(at):
    """Return :data:`BURSTS` from ``at`` s on, as ``Scenario.gaps``."""
    return tuple((round(at + offset, 3), count) for offset, count in BURSTS)
