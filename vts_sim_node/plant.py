"""
The true plant of the simulated VTS actuator, integrated with a fixed step.

Mechanics: eq. (1) with the nonlinear gravity term, the stiffness K_s(q_s(t)) of the rod
(11) set by the bearing position, link friction (3) and drive friction (4). Electrics: each
motor follows eq. (9) with its inductance, ``L dI/dt = U - R I - k_b i_G qdot``, driven by a
current loop (first-order closed loop of configurable bandwidth, current and voltage
saturation). The counter-bearing axis is a second motor on a ball screw moving the bearing
(active rod length q_s) against Coulomb and viscous friction between hard end stops.

Integration (one step of ``dt``, semi-implicit):

1. the current loop and the electrics are advanced exactly/implicitly (stable for any dt);
2. velocities are updated with the forces at the current positions, Coulomb friction
   handled at velocity level: if the friction-free velocity change cannot overcome the
   static friction, the body sticks (v = 0) — no chatter, no drift, no smoothing width;
3. positions are updated with the new velocities (symplectic Euler), then end stops clamp.

Everything is scalar ``math`` for speed (numpy scalars are ~10x slower per operation).
The configuration (Table 1, the bearing axis, the drives) is :mod:`vts_sim_node.plant_config`.
"""

import math

from vts_sim_node.plant_config import PlantConfig


class PlantState:
    """Mutable true state (SI): link, drive, bearing, motor currents and energy counters."""

    __slots__ = ('time', 'q_l', 'v_l', 'q_a', 'v_a', 'q_s', 'v_s', 'i_a', 'i_s', 'u_a', 'u_s',
                 'brake', 'end_stop', 'saturated', 'energy')

    def __init__(self, q_l=0.0, q_a=0.0, q_s=0.2):
        """Start at rest at the given angles (rad) and bearing position (m)."""
        self.time = 0.0
        self.q_l, self.v_l, self.q_a, self.v_a = q_l, 0.0, q_a, 0.0
        self.q_s, self.v_s = q_s, 0.0
        self.i_a = self.i_s = self.u_a = self.u_s = 0.0
        self.brake = False
        self.end_stop = 0          # -1 at the stiff stop, +1 at the soft stop
        self.saturated = False     # a current or voltage limit was hit in the last step
        self.energy = EnergyLedger()


class EnergyLedger:
    """Integrated energy flows (J) for the energy-balance check."""

    __slots__ = ('electrical_drive', 'electrical_bearing', 'copper', 'friction_link',
                 'friction_drive', 'friction_bearing', 'mechanical_drive', 'brake', 'end_stop',
                 # the abs convention at the physics step: |tau q_a'| (7), |U I| (10) of the
                 # drive, and the drive's own copper loss R I^2 (``copper`` adds the bearing's)
                 'mechanical_drive_abs', 'electrical_drive_abs', 'copper_drive')

    def __init__(self):
        """Start every counter at zero."""
        for name in self.__slots__:
            setattr(self, name, 0.0)


class Plant:
    """Fixed-step integrator of the true plant. Call :meth:`step` with current setpoints."""

    def __init__(self, config=PlantConfig(), state=None):
        """Prepare constants of the integrator for ``config``."""
        self.config = config
        self.state = state or PlantState(q_s=0.5 * (config.rod.min_bearing_position
                                                    + config.rod.max_bearing_position))
        m, axis, lim = config.model, config.axis, config.limits
        self._lag = math.exp(-2.0 * math.pi * lim.current_loop_bandwidth * config.physics_step)
        self._stribeck_span = m.drive_stribeck_friction - m.drive_coulomb_friction
        self._drive_gain = m.gear_ratio * m.torque_constant
        self._drive_emf = m.back_emf_constant * m.gear_ratio
        self._axis_force = axis.torque_constant * axis.transmission
        self._axis_mass = axis.equivalent_mass

    def stiffness(self, bearing_position=None):
        """Return the true K_s (N*m/rad) for a bearing position (m), eq. (11)."""
        q_s = self.state.q_s if bearing_position is None else bearing_position
        return self.config.rod.torsional_rigidity / q_s

    def step(self, drive_current, bearing_current, steps=1):
        """
        Advance ``steps`` physics steps holding the two current setpoints (A).

        The loop works on local variables (this is the simulator's hot path) and writes
        the state and the energy ledger back at the end.
        """
        cfg, s, ledger = self.config, self.state, self.state.energy
        m, axis, rod, lim = cfg.model, cfg.axis, cfg.rod, cfg.limits
        dt = cfg.physics_step
        sin, exp, log = math.sin, math.exp, math.log
        c, gk, inertia_l, inertia_a = m.gravity_stiffness, rod.torsional_rigidity, \
            m.link_inertia, m.actuator_inertia
        mass_s, force_gain = self._axis_mass, self._axis_force
        fric_l = dt * m.link_coulomb_friction / inertia_l
        coul_a, span, form = m.drive_coulomb_friction, self._stribeck_span, \
            m.drive_stribeck_form_factor
        inv_vs, sigma = 1.0 / m.drive_stribeck_velocity, m.drive_viscous_friction
        fric_s, visc_s = dt * axis.coulomb_friction / mass_s, axis.viscous_friction
        q_min, q_max = rod.min_bearing_position, rod.max_bearing_position
        drive_gain, transmission = self._drive_gain, axis.transmission
        # current setpoints: saturated once, the loop then tracks them
        limit_a, limit_s = lim.drive_current_limit, lim.bearing_current_limit
        sat_cmd = abs(drive_current) > limit_a or abs(bearing_current) > limit_s
        set_a = max(-limit_a, min(limit_a, drive_current))
        set_s = max(-limit_s, min(limit_s, bearing_current))
        lag, supply, emf_a = self._lag, lim.supply_voltage, self._drive_emf
        res_a, ind_a = m.resistance, m.inductance
        res_s, ind_s = axis.resistance, axis.inductance
        dt_l, dt_a, dt_s = dt / inertia_l, dt / inertia_a, dt / mass_s
        emf_s = axis.torque_constant * transmission
        q_l, v_l, q_a, v_a, q_s, v_s = s.q_l, s.v_l, s.q_a, s.v_a, s.q_s, s.v_s
        i_a, i_s, brake = s.i_a, s.i_s, s.brake
        e_el_a = e_el_s = e_cu = e_fl = e_fa = e_fs = e_mech = e_brake = e_stop = 0.0
        e_mech_abs = e_el_a_abs = e_cu_a = 0.0
        saturated, end_stop, u_a, u_s = sat_cmd, 0, s.u_a, s.u_s
        for _ in range(steps):
            # 1. electrics: each current follows its loop; U I enters the motor
            i_a0, i_s0 = i_a, i_s
            # each current loop is first order with the configured bandwidth (exact
            # discretisation); if it needs more than the supply voltage, the voltage
            # saturates and eq. (9) is integrated implicitly with it (inlined for speed).
            # Torque and force use the step's mean current (trapezoid): the end value made
            # the motor's impulse, and so the energy, first order in dt.
            emf = emf_a * v_a
            i_a = set_a + (i_a - set_a) * lag
            u_a = ind_a * (i_a - i_a0) / dt + res_a * i_a + emf
            if not -supply <= u_a <= supply:
                u_a = supply if u_a > 0.0 else -supply
                i_a = (i_a0 + dt / ind_a * (u_a - emf)) / (1.0 + dt * res_a / ind_a)
                saturated = True
            emf = emf_s * v_s                 # the same loop for the bearing motor
            i_s = set_s + (i_s - set_s) * lag
            u_s = ind_s * (i_s - i_s0) / dt + res_s * i_s + emf
            if not -supply <= u_s <= supply:
                u_s = supply if u_s > 0.0 else -supply
                i_s = (i_s0 + dt / ind_s * (u_s - emf)) / (1.0 + dt * res_s / ind_s)
                saturated = True
            i_a_mid, i_s_mid = 0.5 * (i_a0 + i_a), 0.5 * (i_s0 + i_s)
            p_el_a, p_cu_a = u_a * i_a_mid, res_a * i_a_mid * i_a_mid
            e_el_a += p_el_a
            e_el_a_abs += abs(p_el_a)
            e_el_s += u_s * i_s_mid
            e_cu_a += p_cu_a
            e_cu += p_cu_a + res_s * i_s_mid * i_s_mid

            # 2. velocities with Coulomb friction at velocity level (stick if it can stop)
            twist = q_a - q_l
            spring = gk / q_s * twist
            torque = drive_gain * i_a_mid
            v_l0, v_a0, v_s0 = v_l, v_a, v_s
            free = v_l + dt_l * (spring - c * sin(q_l))
            v_l = 0.0 if abs(free) <= fric_l else (free - fric_l if free > 0.0 else
                                                   free + fric_l)
            friction_l = (v_l - free) * inertia_l / dt
            if brake:
                brake_torque = -(v_a0 * inertia_a / dt + torque - spring)
                v_a, friction_a = 0.0, 0.0
            else:
                brake_torque = 0.0
                speed = abs(v_a0)
                level = coul_a + span * exp(-exp(form * log(speed * inv_vs))) if speed > 0.0 \
                    else coul_a
                free = v_a0 + dt_a * (torque - spring - sigma * v_a0)
                step_a = dt_a * level
                v_a = 0.0 if abs(free) <= step_a else (free - step_a if free > 0.0 else
                                                       free + step_a)
                friction_a = (v_a - free) * inertia_a / dt - sigma * v_a0
            # the twisted rod pushes the bearing toward the soft end: -dE/dq_s of
            # E = G I_t (q_a - q_l)^2 / (2 q_s), so moving it under load costs work
            force = force_gain * i_s_mid + 0.5 * spring * twist / q_s
            free = v_s0 + dt_s * (force - visc_s * v_s0)
            v_s = 0.0 if abs(free) <= fric_s else (free - fric_s if free > 0.0 else
                                                   free + fric_s)
            friction_s = (v_s - free) * mass_s / dt - visc_s * v_s0

            # energy flows at mid-step velocities (consistent with symplectic Euler)
            v_a_mid = 0.5 * (v_a0 + v_a)
            e_mech += torque * v_a_mid
            e_mech_abs += abs(torque * v_a_mid)
            e_fl -= friction_l * 0.5 * (v_l0 + v_l)
            e_fa -= friction_a * v_a_mid
            e_fs -= friction_s * 0.5 * (v_s0 + v_s)
            e_brake -= brake_torque * v_a_mid

            # 3. positions, then the hard end stops of the bearing
            q_l += dt * v_l
            q_a += dt * v_a
            q_s += dt * v_s
            end_stop = 0
            if q_s <= q_min:
                q_s, end_stop = q_min, -1
                if v_s < 0.0:
                    e_stop += 0.5 * mass_s * v_s * v_s
                    v_s = 0.0
            elif q_s >= q_max:
                q_s, end_stop = q_max, 1
                if v_s > 0.0:
                    e_stop += 0.5 * mass_s * v_s * v_s
                    v_s = 0.0
        s.q_l, s.v_l, s.q_a, s.v_a, s.q_s, s.v_s = q_l, v_l, q_a, v_a, q_s, v_s
        s.i_a, s.i_s, s.u_a, s.u_s = i_a, i_s, u_a, u_s
        s.saturated, s.end_stop = saturated, end_stop
        s.time += steps * dt
        ledger.electrical_drive += e_el_a * dt
        ledger.electrical_bearing += e_el_s * dt
        ledger.copper += e_cu * dt
        ledger.friction_link += e_fl * dt
        ledger.friction_drive += e_fa * dt
        ledger.friction_bearing += e_fs * dt
        ledger.mechanical_drive += e_mech * dt
        ledger.mechanical_drive_abs += e_mech_abs * dt
        ledger.electrical_drive_abs += e_el_a_abs * dt
        ledger.copper_drive += e_cu_a * dt
        ledger.brake += e_brake * dt
        ledger.end_stop += e_stop

    def stored_energy(self):
        """Kinetic + spring + gravity + magnetic energy of the true state, in J."""
        cfg, s = self.config, self.state
        m = cfg.model
        k_s = cfg.rod.torsional_rigidity / s.q_s
        return (0.5 * m.link_inertia * s.v_l ** 2 + 0.5 * m.actuator_inertia * s.v_a ** 2
                + 0.5 * self._axis_mass * s.v_s ** 2 + 0.5 * k_s * (s.q_a - s.q_l) ** 2
                + m.gravity_stiffness * (1.0 - math.cos(s.q_l))
                + 0.5 * m.inductance * s.i_a ** 2 + 0.5 * cfg.axis.inductance * s.i_s ** 2)

    def drive_torque(self):
        """Return the true drive torque at the gear output, i_G k_t I, in N*m (eq. 8)."""
        return self._drive_gain * self.state.i_a

    def current_for_torque(self, torque):
        """Drive current setpoint (A) for a gear-output torque (N*m), eq. (8)."""
        return torque / self._drive_gain

    def current_for_force(self, force):
        """Bearing current setpoint (A) for a bearing force (N)."""
        return force / self._axis_force

    def force_for_current(self, current):
        """Bearing force (N) produced by a bearing motor current (A)."""
        return current * self._axis_force
