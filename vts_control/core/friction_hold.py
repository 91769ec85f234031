"""
Holding the spring torque with the drive's static friction (beyond the paper).

At antiresonance the drive stands still between the small steps that feed the link's
friction loss (eq. (5): q_a,d steps by 2 tau_f,l / K_s at each link reversal). A drive
at rest sticks while |tau - K_s (q_a - q_l)| <= tau_coul (eq. (4) at zero speed), so while
it stands still any torque in that band gives the same motion, and the cheapest in copper
(R I^2 with I from eq. (8)) is the one closest to zero:

    tau_hold = s - clip(s, -h tau_coul, h tau_coul),   s = K_s (q_a - q_l)

with a share h < 1 left as margin for friction the model overestimates. The control law's
own torque is replaced by it only where that torque would not break the drive loose
either (its friction load |tau - s| below ``BREAKAWAY`` tau_coul), blended smoothly from
``BLEND`` tau_coul on, and weighted by how still the drive is (desired and estimated
speed against ``hold_speed``). Where the law wants the drive to move, its torque passes.
"""

#: friction load (share of tau_coul) up to which the hold torque replaces the law's
BLEND = 0.7
#: friction load (share of tau_coul) from which the law's torque passes unchanged
BREAKAWAY = 0.95


def stillness(desired_speed, estimated_speed, hold_speed):
    """Return 1 for a drive at rest, falling linearly to 0 at ``hold_speed`` (rad/s)."""
    return max(0.0, 1.0 - (abs(desired_speed) + abs(estimated_speed)) / hold_speed)


def held_torque(torque, spring, coulomb, share, still):
    """Return the torque to command: ``torque`` moved toward the hold torque (see above)."""
    load = abs(torque - spring)
    if share <= 0.0 or still <= 0.0 or load >= BREAKAWAY * coulomb:
        return torque
    limit = share * coulomb
    target = spring - max(-limit, min(limit, spring))
    blend = still * min(1.0, (BREAKAWAY * coulomb - load) / ((BREAKAWAY - BLEND) * coulomb))
    return torque + blend * (target - torque)
