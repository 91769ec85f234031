"""
The torsion-rod map, eq. (11): K_s(q_s) = G*I_t / q_s, its inverse, and the rod's push.

``G*I_t`` is an assumption (the paper gives none): see ``config/vts_params.yaml`` and
:data:`vts_control.core.parameters.ROD_SPEC`. The measured map from ``vts calibrate``
replaces it when a calibration table is given.
"""

import numpy as np

from vts_control.core.errors import InfeasibleError


def stiffness_from_length(active_length, rod):
    """K_s in N*m/rad for an active length q_s in m, eq. (11)."""
    active_length = np.asarray(active_length, dtype=float)
    if np.any(active_length <= 0.0):
        raise InfeasibleError(f'active length q_s = {active_length} m must be > 0')
    return rod.torsional_rigidity / active_length


def length_from_stiffness(stiffness, rod):
    """Active length q_s in m that gives stiffness K_s in N*m/rad, inverse of eq. (11)."""
    stiffness = np.asarray(stiffness, dtype=float)
    if np.any(stiffness <= 0.0):
        raise InfeasibleError(f'stiffness K_s = {stiffness} N*m/rad must be > 0')
    return rod.torsional_rigidity / stiffness


def stiffness_range(rod):
    """(K_min, K_max) in N*m/rad reachable between the rod's end stops."""
    return (rod.torsional_rigidity / rod.max_bearing_position,
            rod.torsional_rigidity / rod.min_bearing_position)


def rod_push(torsional_rigidity, twist, active_length):
    """
    Return the twisted rod's force on the counter bearing (N, toward the soft end, +q_s).

    -dE/dq_s of the spring energy E = G I_t (q_a - q_l)^2 / (2 q_s) of eq. (11), with
    ``twist`` = q_a - q_l (rad) and ``active_length`` = q_s (m, > 0). It grows with the
    square of the twist: 97 N at 10 deg and 3 Hz on 194.8 N*m/rad (Table 1), to which a
    position gain of 20,000 N/m alone gives 5 mm, 6 % of K_s at twice the motion's frequency.
    """
    return 0.5 * torsional_rigidity * twist * twist / (active_length * active_length)
