"""
Energy per oscillation from *measured* data in a bag: eq. (7) and eq. (10).

Mechanical power: the drive torque from the measured current (``joint_states`` effort of
``drive``, eq. (8)) times the encoder-based drive velocity. Electrical power: ``U I`` of the
drive motor from ``motor_state``. Power is integrated over consecutive windows of one
period of the dominant frequency (from ``dominant_tone``, or given), with the convention
``abs`` (default), ``positive`` or ``net``. Where ``ground_truth`` is present the true
mechanical and electrical energy of the same windows is reported next to it.
"""

from dataclasses import dataclass, field
from typing import Dict, List, Optional

import numpy as np
from vts_control.analysis.harmonics import harmonic_residual
from vts_control.core.energy import check_convention, reduce_power


@dataclass
class Oscillation:
    """One window of one dominant period: start time (s) and energies (J)."""

    start: float
    mechanical: float
    electrical: float
    true_mechanical: Optional[float] = None
    true_electrical: Optional[float] = None
    peak_power: float = 0.0


@dataclass
class EnergyReport:
    """Per-oscillation energies and the before/after summary around the adaptation."""

    period: float
    convention: str
    oscillations: List[Oscillation] = field(default_factory=list)
    enabled_at: Optional[float] = None
    summary: Dict[str, Dict[str, float]] = field(default_factory=dict)
    first_state: Optional[float] = None     # s: the stamp of the bag's first joint state


def _column(topic_data, name, kind):
    times, names, position, velocity, effort = topic_data
    index = names.index(name)
    return times, {'position': position, 'velocity': velocity, 'effort': effort}[kind][:, index]


def _window_energy(times, power, start, end, convention):
    """
    Return the energy of ``power`` (W) in [``start``, ``end``): each message times its span.

    Each message's power is the mean since the message before it; the first in the window
    is taken over the median span. A message lost on the way leaves a longer span to the
    next one, which the simulator fills with the mean of both periods
    (:mod:`vts_sim_node.outputs`); a fixed step per message dropped that energy (5 % of it
    with 5 % of the states lost).
    """
    inside = (times >= start) & (times < end)
    if np.count_nonzero(inside) < 2:
        return float('nan')
    t = times[inside]
    spans = np.diff(t, prepend=t[0] - np.median(np.diff(t)))
    return float(np.sum(reduce_power(power[inside], convention) * spans))


def _true_energy(times, mean, mean_abs, start, end, convention):
    """
    Return the true energy of a window from the simulator's per-period means of a power.

    ``mean_abs`` is the mean of its absolute value over each period (|tau q_a'|, |U I|),
    integrated at the physics step: the abs (and, as (abs + net) / 2, the positive) energy
    then includes the sign changes inside a period, which |mean| would miss. Bags without
    it (zeros) use the mean itself.
    """
    if convention == 'net' or not np.any(mean_abs):
        return _window_energy(times, mean, start, end, convention)
    absolute = _window_energy(times, mean_abs, start, end, 'net')
    if convention == 'abs':
        return absolute
    return 0.5 * (absolute + _window_energy(times, mean, start, end, 'net'))


def dominant_period(data, default=None):
    """Return the period (s) of the median dominant frequency in the bag, else ``default``."""
    tone = data.get('dominant_tone')
    if tone is not None:
        times, names, position, _, _ = tone
        valid = position[:, names.index('valid')] > 0.5
        if np.any(valid):
            return 1.0 / float(np.median(position[valid, names.index('frequency')]))
    if default is None:
        raise ValueError('no dominant_tone in the bag: give the period')
    return default


def analyse(data, convention='abs', period=None, settle=1.5, span=4.0):
    """Energy per oscillation over the whole bag and before/after the adaptation."""
    check_convention(convention)
    period = period if period is not None else dominant_period(data)
    t, torque = _column(data['joint_states'], 'drive', 'effort')
    _, speed = _column(data['joint_states'], 'drive', 'velocity')
    mechanical = torque * speed
    electrical = None
    if 'motor_state' in data:
        te, electrical = _column(data['motor_state'], 'drive', 'effort')
    truth = data.get('ground_truth')
    if truth is not None:
        tt, true_mech = _column(truth, 'drive_power', 'position')
        _, true_mech_abs = _column(truth, 'drive_power', 'velocity')
        _, true_el = _column(truth, 'drive_motor', 'effort')
        _, true_el_abs = _column(truth, 'drive_power', 'effort')
    report = EnergyReport(period, convention, first_state=float(t[0]))
    start = t[0]
    while start + period <= t[-1]:
        end = start + period
        osc = Oscillation(start, _window_energy(t, mechanical, start, end, convention),
                          _window_energy(te, electrical, start, end, convention)
                          if electrical is not None else float('nan'))
        inside = (t >= start) & (t < end)
        osc.peak_power = float(np.max(np.abs(mechanical[inside]))) if inside.any() else 0.0
        if truth is not None:
            osc.true_mechanical = _true_energy(tt, true_mech, true_mech_abs, start, end,
                                               convention)
            osc.true_electrical = _true_energy(tt, true_el, true_el_abs, start, end,
                                               convention)
        report.oscillations.append(osc)
        start = end
    state = data.get('stiffness/state')
    if state is not None:
        ts, enabled = _column(state, 'enabled', 'position')
        switched = np.nonzero(np.diff((enabled > 0.5).astype(int)) == 1)[0]
        if switched.size:
            report.enabled_at = float(ts[switched[0] + 1])
    if report.enabled_at is not None:
        before = [o for o in report.oscillations
                  if report.enabled_at - span <= o.start and o.start + period <= report.enabled_at]
        after = [o for o in report.oscillations
                 if report.enabled_at + settle <= o.start <= report.enabled_at + settle + span]
        for label, group in (('before', before), ('after', after)):
            if group:
                report.summary[label] = {
                    key: float(np.mean([getattr(o, key) for o in group]))
                    for key in ('mechanical', 'electrical', 'true_mechanical',
                                'true_electrical', 'peak_power')
                    if all(getattr(o, key) is not None for o in group)}
                report.summary[label]['oscillations'] = len(group)
                if 'drive/command' in data:
                    report.summary[label]['torque_residual'] = command_residual(
                        data['drive/command'], group[0].start, group[-1].start + period,
                        period)
    return report


def command_residual(command, start, end, period, harmonics=5):
    """
    Return the RMS (N*m) of the drive torque command in [start, end) that is not the motion.

    What is left after fitting ``harmonics`` harmonics of the dominant period (issue 12):
    encoder rounding and stick-slip fed back, chatter; NaN if the window holds no command.
    """
    t, names, _, _, effort = command
    inside = (np.asarray(t) >= start) & (np.asarray(t) < end)
    if not inside.any():
        return float('nan')
    x = np.asarray(effort)[inside, list(names).index('drive')]
    residual = harmonic_residual(np.asarray(t)[inside] - start, x, 1.0 / period, harmonics)
    return float(np.sqrt(np.mean(residual ** 2)))
