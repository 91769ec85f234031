"""
Power and energy per oscillation: mechanical (7) and electrical (10).

Conventions for integrating a power signal P(t) (the ideal system is conservative, so the
net integral over a period is ~0 and the paper's maps integrate the magnitude):

- ``abs``: integral of |P| (the paper's, the default),
- ``positive``: integral of max(P, 0) (no recuperation),
- ``net``: integral of P (full recuperation).

Link reversals. With the exact ``sign()`` of eq. (3), eq. (5) makes q_a,d step by
``(s+ - s-) tau_f,l / K_s`` at every link reversal. Smoothing that step makes the energy
depend on the smoothing width and the sample time. Here the energy is split instead into

- the smooth part between reversals, integrated on a fine midpoint grid of the analytic
  eqs. (5)-(10) (converged: it does not change with the sample count, see the tests), and
- the work of each step, in closed form: the drive moves q_a by the step while the link is
  at rest, against the spring torque ``K_s (q_a - q_l)`` (linear in the displacement) and the
  drive friction at zero speed (Coulomb level of eq. (4)). The step is taken as short compared
  with the period (no copper loss: I is bounded, dt -> 0) but without building up kinetic
  energy (the inertial work of an ideal step nets to zero; its magnitude would depend on how
  the step is shaped, which eq. (5) does not say). Electrically the step costs
  ``k_b / k_t`` times its mechanical work, from U I = R I^2 + (k_b / k_t) tau qdot.
"""

import math
from typing import NamedTuple

import numpy as np

from vts_control.core.errors import ParameterError
from vts_control.core.friction import stribeck_shape
from vts_control.core.inverse_dynamics import actuator_motion, actuator_torque
from vts_control.core.motor import electrical_power

CONVENTIONS = ('abs', 'positive', 'net')


class LossCase(NamedTuple):
    """Which losses the inverse-dynamics energy includes (the four cases of Figures 2-3)."""

    name: str
    friction: bool
    electrical: bool
    title: str


LOSS_CASES = {
    'ideal': LossCase('ideal', False, False, 'ideal system, mechanical energy'),
    'friction': LossCase('friction', True, False, 'with friction, mechanical energy'),
    'electrical': LossCase('electrical', False, True, 'electrical losses, electrical energy'),
    'all': LossCase('all', True, True, 'all losses, electrical energy'),
}


def loss_case(name):
    """Look up a :class:`LossCase` by name with a clear error."""
    try:
        return LOSS_CASES[name]
    except KeyError:
        raise ParameterError('case', name, f'must be one of {", ".join(LOSS_CASES)}') from None


def check_convention(convention):
    """Return ``convention`` if it is one of :data:`CONVENTIONS`, else raise."""
    if convention not in CONVENTIONS:
        raise ParameterError('convention', convention, f'must be one of {", ".join(CONVENTIONS)}')
    return convention


def reduce_power(power, convention='abs'):
    """Apply an energy convention to a power signal: |P|, max(P, 0) or P."""
    if convention == 'abs':
        return np.abs(power)
    if convention == 'positive':
        return np.maximum(power, 0.0)
    check_convention(convention)
    return power


def integrate_linear(start, end, length, convention='abs'):
    """Exact integral over [0, length] of y(x) linear from ``start`` to ``end``, reduced."""
    start, end = np.asarray(start, dtype=float), np.asarray(end, dtype=float)
    net = 0.5 * length * (start + end)
    if convention == 'net':
        return net
    total = np.abs(start) + np.abs(end)
    same_sign = start * end >= 0.0
    with np.errstate(invalid='ignore', divide='ignore'):
        crossing = 0.5 * length * (start ** 2 + end ** 2) / np.where(total > 0, total, 1.0)
    absolute = np.where(same_sign, 0.5 * length * total, crossing)
    return absolute if convention == 'abs' else 0.5 * (absolute + net)


def drive_static_friction(model):
    """Drive friction level of eq. (4) in the limit of zero speed, in N*m."""
    return model.drive_coulomb_friction + (
        model.drive_stribeck_friction - model.drive_coulomb_friction) * float(
            stribeck_shape(0.0, model))


def step_energy(spring_torque_before, step, stiffness, model, case, convention='abs'):
    """
    Work of an instantaneous step of q_a,d by ``step`` rad at a link reversal.

    The work density per unit |dq_a| is ``(K_s (q_a - q_l) + tau_static s) s`` with
    ``s = sign(step)``, linear in the displacement; see the module docstring.
    """
    direction = np.sign(step)
    friction = drive_static_friction(model) if case.friction else 0.0
    start = (spring_torque_before + friction * direction) * direction
    end = (spring_torque_before + stiffness * step + friction * direction) * direction
    work = integrate_linear(start, end, np.abs(step), convention)
    if case.electrical:
        work = work * model.back_emf_constant / model.torque_constant
    return work


def drive_demand(link, stiffness, model, with_friction, friction_sign):
    """
    Desired drive torque (N*m) and speed (rad/s) of eqs. (5), (6) between link reversals.

    ``with_friction=False`` is the ideal system (no friction of (3) or (4)).
    """
    model = model if with_friction else model.without_friction()
    motion = actuator_motion(link, stiffness, model, friction_sign)
    return actuator_torque(motion, model, with_friction=with_friction), motion.velocity


def drive_power(torque, speed, model, electrical):
    """Mechanical power tau qdot (7) or electrical power U I (8)-(10), in W."""
    return electrical_power(torque, speed, model) if electrical else torque * speed


def inverse_dynamics_power(link, stiffness, model, case, friction_sign):
    """Instantaneous drive power (W) of eqs. (5)-(7) or (8)-(10) between link reversals."""
    torque, speed = drive_demand(link, stiffness, model, case.friction, friction_sign)
    return drive_power(torque, speed, model, case.electrical)


class OscillationEnergy(NamedTuple):
    """Energy over one oscillation (J), split into its smooth part and the reversal steps."""

    energy: float
    smooth: float
    steps: float
    peak_power: float
    period: float
    reversals: np.ndarray


def energy_per_oscillation(trajectory, stiffness, model, case='all', convention='abs',
                           t_start=0.0, period=None, samples_per_period=2048):
    """
    Energy (J) the drive spends over one period of ``trajectory`` at constant stiffness.

    ``case`` selects the losses (:data:`LOSS_CASES`); ``period`` defaults to the period of
    the dominant component. Link reversals are located exactly and their steps integrated in
    closed form (:func:`step_energy`), so the result converges with the sample count and
    does not depend on any smoothing width.
    """
    case = loss_case(case) if isinstance(case, str) else case
    check_convention(convention)
    if not (math.isfinite(stiffness) and stiffness > 0.0):
        raise ParameterError('stiffness', stiffness, 'must be finite and > 0 N*m/rad')
    period = trajectory.dominant_period if period is None else float(period)
    t_end = t_start + period
    reversals = trajectory.velocity_reversals(t_start, t_end) if case.friction else np.array([])
    edges = np.concatenate(([t_start], reversals, [t_end]))
    smooth, peak = 0.0, 0.0
    for left, right in zip(edges[:-1], edges[1:]):
        count = max(16, int(math.ceil(samples_per_period * (right - left) / period)))
        step = (right - left) / count
        t = left + step * (np.arange(count) + 0.5)
        link = trajectory.derivatives(t)
        power = inverse_dynamics_power(link, stiffness, model, case, np.sign(link[1]))
        smooth += float(np.sum(reduce_power(power, convention)) * step)
        peak = max(peak, float(np.max(np.abs(power))))
    steps = 0.0
    for t_reversal in reversals:
        # qdot_l crosses zero with slope qdd_l: sign(qdot) goes from -sign(qdd) to sign(qdd)
        link_at = trajectory.derivatives(t_reversal)[:, 0]
        sign_after = float(np.sign(link_at[2]))
        sign_before = -sign_after
        spring_before = (model.link_inertia * link_at[2] + model.gravity_stiffness
                         * math.sin(link_at[0]) + model.link_coulomb_friction * sign_before)
        step = model.link_coulomb_friction * (sign_after - sign_before) / stiffness
        steps += float(step_energy(spring_before, step, stiffness, model, case, convention))
    return OscillationEnergy(smooth + steps, smooth, steps, peak, period, reversals)
